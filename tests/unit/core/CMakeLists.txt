evfuse_add_test(test_core SOURCES test_time.cpp LIBS evfuse_core)
