#include "params.hpp"

#include "evfuse/events/config.hpp"

namespace evfuse::event_frames {

namespace {

constexpr double kPeakEventRate = 30e6;     // events/s the frame builder prefaults for
constexpr double kStateBytesPerPixel = 64;  // filters' timestamps, frames, time surface (bound)

cv::Matx33d matrix(const config::Node& n, std::string_view key) {
  const auto v = n.get_list<double>(key);
  if (v.size() != 9) n.fail(key, "expected 9 numbers (row-major 3x3)");
  cv::Matx33d m;
  for (int i = 0; i < 9; ++i) m.val[i] = v[static_cast<std::size_t>(i)];
  return m;
}

std::optional<events::EventAligner::Params> alignment_from_yaml(const config::Node& n,
                                                                SensorSize sensor) {
  events::EventAligner::Params a;
  const bool enabled = n.get<bool>("enabled");
  a.event_size = sensor;
  a.rgb_size = {n.get<int>("rgb_width"), n.get<int>("rgb_height")};
  a.camera_matrix = matrix(n, "camera_matrix");
  a.distortion = n.get_list<double>("distortion");
  a.transform = matrix(n, "transform");
  return enabled ? std::optional(a) : std::nullopt;
}

}  // namespace

Params Params::from_yaml(const config::Node& root) {
  Params p;
  p.service = config::ServiceSection::from_yaml(root.section("service"));
  p.dds = config::DdsSection::from_yaml(root.section("dds"));
  const auto in = root.section("input");
  p.input = {in.get<std::string>("events_topic"), in.get<std::string>("rgb_topic"),
             in.get<std::string>("calibration_topic")};
  const auto s = root.section("sensor");
  p.sensor = {s.get<std::uint16_t>("width"), s.get<std::uint16_t>("height")};
  p.filters = events::filter_chain_from_yaml(root.section("filters"), p.sensor);
  p.accumulation = events::accumulator_from_yaml(root.section("accumulation"), p.sensor);
  p.alignment = alignment_from_yaml(root.section("alignment"), p.sensor);
  const auto out = root.section("output");
  p.output.frame_topic = out.get<std::string>("frame_topic");
  p.output.sensor_id = out.get<std::uint32_t>("sensor_id");
  p.output.report_path = out.get_output_path("report_path");
  return p;
}

config::Issues Params::validate() const {
  config::Issues issues;
  service.validate(issues, "service");
  dds.validate(issues, "dds");
  config::require_writable_file(issues, "output.report_path", output.report_path);
  if (input.events_topic.empty()) issues.push_back({"input.events_topic", "expected a topic"});
  if (sensor.width == 0 || sensor.height == 0) {
    issues.push_back({"sensor.width", "expected the event sensor's size in pixels"});
  }
  for (const auto& i : filters.validate()) issues.push_back(i);
  for (auto i : accumulation.validate()) {
    i.key = "accumulation." + i.key.substr(i.key.find('.') + 1);
    issues.push_back(i);
  }
  const double span_s =
      std::chrono::duration<double>(accumulation.retention + accumulation.window).count();
  config::require_memory(issues, "accumulation.window_s",
                         span_s * kPeakEventRate * static_cast<double>(sizeof(Event)),
                         "(window_s + retention) x 30 Mev/s peak x 16 B per event, prefaulted");
  config::require_memory(issues, "sensor.width",
                         double(sensor.width) * double(sensor.height) * kStateBytesPerPixel,
                         "width x height x 64 B of per-pixel filter and frame state");
  if (accumulation.period.count() == 0 && input.rgb_topic.empty()) {
    issues.push_back({"accumulation.frame_rate_hz",
                      "expected a rate > 0 when input.rgb_topic is empty (no frame times)"});
  }
  if (alignment) {
    for (const auto& i : alignment->validate()) issues.push_back(i);
  }
  if (output.frame_topic.empty()) issues.push_back({"output.frame_topic", "expected a topic"});
  return issues;
}

}  // namespace evfuse::event_frames
