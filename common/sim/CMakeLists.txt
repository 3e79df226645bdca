# @brief evfuse_sim: the roadside scene simulator behind `evfuse simulate` (scene, renderer,
# ESIM-style event generation, RGB camera model, ground truth, video-to-events). Pure: links
# evfuse_core, evfuse_config, evfuse_geometry, evfuse_io, evfuse_events and OpenCV.
evfuse_add_common_library(evfuse_sim
  src/geometry.cpp
  src/raster.cpp
  src/scene.cpp
  src/renderer.cpp
  src/event_generator.cpp
  src/event_stats.cpp
  src/output.cpp
  src/simulator.cpp
  src/video.cpp)
target_link_libraries(evfuse_sim
  PUBLIC evfuse_core evfuse_config evfuse_geometry evfuse_io opencv_core
  PRIVATE evfuse_events opencv_imgproc opencv_imgcodecs opencv_videoio)
target_include_directories(evfuse_sim SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
