evfuse_add_test(test_events
  SOURCES test_spatiotemporal_filter.cpp test_filters.cpp test_anti_flicker_filter.cpp
          test_accumulator.cpp test_alignment.cpp test_packetizer.cpp test_time_guard.cpp
  LIBS evfuse_events opencv_core opencv_imgproc)
