# Service adapters (params and conversion), compiled from the service folders. Skipped under
# EVFUSE_COMMON_ONLY: they need the generated IDL types.
evfuse_add_test(test_motion_service_params
  SOURCES test_motion_params.cpp ${EVFUSE_SOURCE_ROOT}/services/motion/params.cpp
          ${EVFUSE_SOURCE_ROOT}/services/motion/conversion.cpp
  LIBS evfuse_vision evfuse_msgs opencv_imgproc)
target_include_directories(test_motion_service_params PRIVATE ${EVFUSE_SOURCE_ROOT}/services/motion)

if(TARGET evfuse_rgb_camera)
  evfuse_add_test(test_rgb_capture_params
    SOURCES test_rgb_capture_params.cpp ${EVFUSE_SOURCE_ROOT}/services/rgb_capture/params.cpp
    LIBS evfuse_rgb_camera evfuse_config)
endif()

evfuse_add_test(test_calibration_service_params
  SOURCES test_calibration_params.cpp ${EVFUSE_SOURCE_ROOT}/services/calibration/params.cpp
          ${EVFUSE_SOURCE_ROOT}/services/calibration/conversion.cpp
          ${EVFUSE_SOURCE_ROOT}/services/calibration/time_map.cpp
  LIBS evfuse_calib evfuse_msgs)
target_include_directories(test_calibration_service_params PRIVATE
                           ${EVFUSE_SOURCE_ROOT}/services/calibration
                           ${EVFUSE_SOURCE_ROOT}/services/runtime/include)
