#include "evfuse/geometry/config.hpp"

#include <algorithm>
#include <array>
#include <charconv>

namespace evfuse::geometry {

cv::Matx33d matrix_from_yaml(const config::Node& n, std::string_view key) {
  const auto v = n.get_list<double>(key);
  if (v.size() != 9) n.fail(key, "expected 9 numbers, got " + std::to_string(v.size()));
  cv::Matx33d m;
  std::copy(v.begin(), v.end(), m.val);
  return m;
}

TransformModel model_from_yaml(const config::Node& n, std::string_view key) {
  const auto text = n.get<std::string>(key);
  const auto m = parse_transform_model(text);
  if (!m) n.fail(key, "expected one of {affine, homography}, got '" + text + "'");
  return *m;
}

EventToRgb event_to_rgb_from_yaml(const config::Node& n, std::string_view model_key) {
  const TransformModel model = model_from_yaml(n, model_key);
  return {model, matrix_from_yaml(n, "transform")};
}

Result<EventToRgb> read_event_to_rgb_yaml(const std::filesystem::path& path) {
  auto doc = config::Document::open(path);
  if (!doc) return doc.error();
  try {
    const auto root = doc.value().root();
    return event_to_rgb_from_yaml(root, root.has("model") ? "model" : "transform_model");
  } catch (const config::ConfigError& e) {
    return Error{e.what()};
  }
}

void emit_matrix(YAML::Emitter& y, std::string_view key, const cv::Matx33d& m) {
  y << YAML::Key << std::string(key) << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (double v : m.val) y << v;
  y << YAML::EndSeq;
}

void emit_event_to_rgb(YAML::Emitter& y, const EventToRgb& t) {
  y << YAML::Key << "model" << YAML::Value << std::string(to_string(t.model()));
  emit_matrix(y, "transform", t.matrix());
}

std::string matrix_flow_text(const cv::Matx33d& m) {
  std::string s = "[";
  for (int i = 0; i < 9; ++i) {
    std::array<char, 32> buf{};
    const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), m.val[i]);
    s += (i ? ", " : "") + std::string(buf.data(), r.ptr);
  }
  return s + "]";
}

}  // namespace evfuse::geometry
