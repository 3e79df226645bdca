evfuse_add_test(test_core SOURCES test_time.cpp test_frame_clock.cpp LIBS evfuse_core)
