# @brief The service's testable core (no DDS): intake window and drift monitor.
add_library(evfuse_calibration_core STATIC window.cpp drift_monitor.cpp)
target_include_directories(evfuse_calibration_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(evfuse_calibration_core PUBLIC evfuse_calib evfuse_core opencv_core)
evfuse_warnings(evfuse_calibration_core)

evfuse_add_service(calibration SOURCES main.cpp application.cpp params.cpp
                   LIBS evfuse_calibration_core evfuse_calib opencv_imgproc)
