# @brief evfuse_eval: detection evaluation on 2-D boxes (matching, VOC/COCO AP, precision,
# recall, groups, PR curves, confidence ablation) and its JSON / Markdown reports. Pure C++:
# evfuse_core, evfuse_io (OpenLABEL), nlohmann_json (private).
evfuse_add_common_library(evfuse_eval
  src/dataset.cpp
  src/evaluator.cpp
  src/format.cpp
  src/perturb.cpp)
target_link_libraries(evfuse_eval PUBLIC evfuse_core evfuse_io PRIVATE nlohmann_json::nlohmann_json)
