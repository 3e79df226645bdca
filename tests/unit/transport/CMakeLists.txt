evfuse_add_test(test_dds SOURCES test_shm_cleanup.cpp test_pubsub.cpp test_waitset.cpp
                test_datasharing_failure.cpp LIBS evfuse_dds)
