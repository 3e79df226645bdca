evfuse_add_test(test_vision
  SOURCES test_frame_difference.cpp test_motion_vtest.cpp test_intrinsics.cpp
          test_motion_config.cpp test_frame_source.cpp test_plot.cpp
  LIBS evfuse_vision opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
target_compile_definitions(test_vision PRIVATE
  EVFUSE_OPENCV_SAMPLES_DIR="/usr/share/doc/opencv-doc/examples/data")
