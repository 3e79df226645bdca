evfuse_add_test(test_dds SOURCES test_shm_cleanup.cpp test_pubsub.cpp LIBS evfuse_dds)
