#include "evfuse/dataset/config.hpp"

namespace evfuse::dataset {

LabelConfig LabelConfig::from_yaml(const config::Node& root) {
  LabelConfig c;
  const config::Node label = root.section("label");
  c.labels.min_score = label.get<float>("conf");
  c.labels.moving_fraction = label.get<double>("moving_fraction");
  c.labels.min_visible_fraction = label.get<double>("min_visible_fraction");
  c.min_calibration_overlap = label.get<double>("min_calibration_overlap");
  c.split = label.get<std::string>("split");
  const config::Node q = root.section("quality");
  c.quality.min_box_events = q.get<int>("min_box_events");
  c.quality.max_empty_share = q.get<double>("max_empty_share");
  c.quality.count_window = q.get<int>("count_window");
  c.quality.max_count_jump = q.get<int>("max_count_jump");
  c.quality.max_count_jump_ratio = q.get<double>("max_count_jump_ratio");
  const config::Node files = root.section("configs");
  c.event_frames_config = files.get_path("event_frames");
  c.motion_config = files.get_path("motion");
  c.detector_config = files.get_path("detector");
  c.blend_config = files.get_path("blend");
  return c;
}

config::Issues LabelConfig::validate() const {
  config::Issues issues = labels.validate();
  const config::Issues q = quality.validate();
  issues.insert(issues.end(), q.begin(), q.end());
  config::require_range(issues, "label.min_calibration_overlap", min_calibration_overlap, 0, 1);
  if (auto plan = SplitPlan::parse(split); !plan) {
    issues.push_back({"label.split", plan.error().message});
  }
  return issues;
}

}  // namespace evfuse::dataset
