# rgb_capture needs Aravis 0.8 (libaravis-dev). A build without it must say so explicitly
# (-DEVFUSE_WITH_ARAVIS=OFF); otherwise a missing package is a configure error, not a silent skip.
option(EVFUSE_WITH_ARAVIS "Build evfuse-rgb_capture (GigE Vision cameras through Aravis 0.8)" ON)
if(NOT EVFUSE_WITH_ARAVIS)
  message(STATUS "evfuse: EVFUSE_WITH_ARAVIS=OFF, evfuse-rgb_capture is not built")
  return()
endif()
pkg_check_modules(ARAVIS IMPORTED_TARGET GLOBAL aravis-0.8)
if(NOT ARAVIS_FOUND)
  message(FATAL_ERROR "aravis-0.8 not found: apt-get install libaravis-dev "
                      "(or configure with -DEVFUSE_WITH_ARAVIS=OFF to build without rgb_capture)")
endif()

add_library(evfuse_rgb_camera STATIC camera.cpp features.cpp)
target_include_directories(evfuse_rgb_camera PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(evfuse_rgb_camera PUBLIC evfuse_vision evfuse_core PkgConfig::ARAVIS)
evfuse_warnings(evfuse_rgb_camera)

evfuse_add_service(rgb_capture SOURCES main.cpp application.cpp params.cpp
                   LIBS evfuse_rgb_camera evfuse_vision nlohmann_json::nlohmann_json)
