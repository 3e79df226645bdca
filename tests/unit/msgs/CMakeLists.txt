evfuse_add_test(test_msgs SOURCES test_msg_layout.cpp LIBS evfuse_msgs)
