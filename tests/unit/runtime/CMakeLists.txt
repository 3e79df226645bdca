evfuse_add_test(test_service SOURCES test_health.cpp test_stop.cpp LIBS evfuse_service_runtime)
