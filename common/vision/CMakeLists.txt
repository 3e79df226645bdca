# @brief evfuse_vision: pure RGB-frame algorithms (motion masks with camera-motion rejection,
# chessboard intrinsics, undistortion). Links only evfuse_core, evfuse_config and OpenCV.
evfuse_add_common_library(evfuse_vision
  src/frame_difference.cpp
  src/knn_refinement.cpp
  src/camera_motion.cpp
  src/motion_pipeline.cpp
  src/config.cpp
  src/intrinsics.cpp
  src/undistorter.cpp
  src/bayer.cpp
  src/frame_source.cpp
  src/plot.cpp)
target_link_libraries(evfuse_vision
  PUBLIC evfuse_core evfuse_config opencv_core
  PRIVATE opencv_imgproc opencv_video opencv_calib3d opencv_imgcodecs opencv_videoio yaml-cpp)
target_include_directories(evfuse_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

if(EVFUSE_BUILD_TESTS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(bench_vision_motion bench/bench_motion.cpp)
    target_link_libraries(bench_vision_motion
      PRIVATE evfuse_vision opencv_imgproc opencv_videoio benchmark::benchmark)
    target_compile_definitions(bench_vision_motion PRIVATE
      EVFUSE_OPENCV_SAMPLES_DIR="/usr/share/doc/opencv-doc/examples/data")
    evfuse_warnings(bench_vision_motion)
  endif()
endif()
