evfuse_add_test(test_sim
  SOURCES test_geometry.cpp test_event_generator.cpp test_event_stats.cpp test_simulator.cpp
          test_sim_geometry_truth.cpp test_video_to_events.cpp
  LIBS evfuse_sim evfuse_io evfuse_events opencv_core opencv_imgproc opencv_imgcodecs)
target_compile_definitions(test_sim PRIVATE
  EVFUSE_OPENCV_SAMPLES_DIR="/usr/share/doc/opencv-doc/examples/data")
