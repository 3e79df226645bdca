evfuse_add_test(test_geometry
  SOURCES test_transform.cpp test_config.cpp
  LIBS evfuse_geometry evfuse_config opencv_core)
