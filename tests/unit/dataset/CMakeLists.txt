evfuse_add_test(test_dataset
  SOURCES test_pseudo_labels.cpp test_quality.cpp test_split.cpp test_config.cpp
  LIBS evfuse_dataset evfuse_config opencv_core)
