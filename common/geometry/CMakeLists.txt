# @brief evfuse_geometry: the event -> RGB transform (affine or homography) shared by calib, sim,
# events and the tools, with its validity check and YAML. Pure: links evfuse_core,
# evfuse_config and OpenCV core.
evfuse_add_common_library(evfuse_geometry
  src/transform.cpp
  src/config.cpp)
target_link_libraries(evfuse_geometry PUBLIC evfuse_core evfuse_config opencv_core)
target_include_directories(evfuse_geometry SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
