#include "evfuse/vision/config.hpp"

#include <array>
#include <string>
#include <utility>

namespace evfuse::vision {

namespace {

/// @brief Reads `key` as one of `names` and returns the matching value.
template <class E, std::size_t N>
E read_enum(const config::Node& n, std::string_view key,
            const std::array<std::pair<std::string_view, E>, N>& names) {
  const auto value = n.get<std::string>(key);
  std::string expected;
  for (const auto& [name, e] : names) {
    if (value == name) return e;
    expected += (expected.empty() ? "" : ", ") + std::string(name);
  }
  n.fail(key, "expected one of {" + expected + "}, got '" + value + "'");
}

constexpr std::array<std::pair<std::string_view, MotionPipeline::Difference>, 2> kDifferences{
    {{"two_frame", MotionPipeline::Difference::kTwoFrame},
     {"three_frame", MotionPipeline::Difference::kThreeFrame}}};
constexpr std::array<std::pair<std::string_view, FlowRule>, 2> kRules{
    {{"length", FlowRule::kLength}, {"residual", FlowRule::kResidual}}};
constexpr std::array<std::pair<std::string_view, GlobalModel>, 2> kModels{
    {{"translation", GlobalModel::kTranslation}, {"similarity", GlobalModel::kSimilarity}}};

template <class E, std::size_t N>
std::string_view name_of(E e, const std::array<std::pair<std::string_view, E>, N>& names) {
  for (const auto& [name, v] : names) {
    if (v == e) return name;
  }
  return "?";
}

}  // namespace

DifferenceParams difference_from_yaml(const config::Node& n) {
  DifferenceParams p;
  p.threshold = n.get<int>("threshold");
  p.blur_kernel = n.get<int>("blur_kernel");
  p.open_kernel = n.get<int>("open_kernel");
  p.close_kernel = n.get<int>("close_kernel");
  return p;
}

CameraMotionRejector::Params camera_motion_from_yaml(const config::Node& n) {
  CameraMotionRejector::Params p;
  p.max_features = n.get<int>("max_features");
  p.quality_level = n.get<double>("quality_level");
  p.min_distance_px = n.get<double>("min_distance_px");
  p.block_size = n.get<int>("block_size");
  p.lk_window = n.get<int>("lk_window");
  p.lk_levels = n.get<int>("lk_levels");
  p.c_px = n.get<double>("c_px");
  p.rule = read_enum(n, "rule", kRules);
  p.model = read_enum(n, "model", kModels);
  p.scale = n.get<double>("scale");
  p.min_tracks = n.get<int>("min_tracks");
  p.tolerance_px = n.get<double>("tolerance_px");
  return p;
}

KnnRefinement::Params knn_from_yaml(const config::Node& n) {
  KnnRefinement::Params p;
  p.history = n.get<int>("history");
  p.dist2_threshold = n.get<double>("dist2_threshold");
  p.detect_shadows = n.get<bool>("detect_shadows");
  p.learning_rate = n.get<double>("learning_rate");
  p.scale = n.get<double>("scale");
  return p;
}

MotionPipeline::Params motion_from_yaml(const config::Node& n) {
  MotionPipeline::Params p;
  p.difference = read_enum(n, "difference", kDifferences);
  p.mask = difference_from_yaml(n.section("mask"));
  p.stabilise = n.get<bool>("stabilise");
  p.camera = camera_motion_from_yaml(n.section("camera_motion"));
  const auto knn = n.section("knn");
  p.knn = knn.get<bool>("enabled");
  p.knn_params = knn_from_yaml(knn);
  p.gate_by_tracks = n.get<bool>("gate_by_tracks");
  p.gate_radius_px = n.get<int>("gate_radius_px");
  return p;
}

std::string_view to_string(MotionPipeline::Difference d) { return name_of(d, kDifferences); }
std::string_view to_string(FlowRule r) { return name_of(r, kRules); }
std::string_view to_string(GlobalModel m) { return name_of(m, kModels); }

}  // namespace evfuse::vision
