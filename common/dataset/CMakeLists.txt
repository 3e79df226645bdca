# @brief evfuse_dataset: the dataset tooling's algorithms (pseudo-labels L-RGB / L-EB, the
# quality filter, splits by scenario). Pure: evfuse_core, evfuse_config, evfuse_fusion (the motion
# share of a box) and OpenCV core.
evfuse_add_common_library(evfuse_dataset
  src/pseudo_labels.cpp
  src/quality.cpp
  src/split.cpp
  src/config.cpp)
target_link_libraries(evfuse_dataset PUBLIC evfuse_core evfuse_config opencv_core
                      PRIVATE evfuse_fusion)
target_include_directories(evfuse_dataset SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
