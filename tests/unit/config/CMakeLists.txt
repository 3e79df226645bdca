evfuse_add_test(test_config SOURCES test_document.cpp LIBS evfuse_config)
