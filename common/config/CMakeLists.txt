evfuse_add_common_library(evfuse_config src/issues.cpp src/document.cpp src/common_params.cpp)
target_link_libraries(evfuse_config PUBLIC evfuse_core yaml-cpp)
