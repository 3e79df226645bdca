evfuse_add_test(test_dds SOURCES test_shm_cleanup.cpp test_pubsub.cpp test_waitset.cpp LIBS evfuse_dds)
