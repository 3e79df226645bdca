#include "params.hpp"

#include "detector_core.hpp"

namespace evfuse::detector {

namespace {

Source source_from_yaml(const config::Node& out) {
  const auto s = out.get<std::string>("source");
  if (s == "rgb") return Source::kRgb;
  if (s == "eb") return Source::kEvents;
  if (s == "ef") return Source::kBlended;
  out.fail("source", "expected rgb | eb | ef, got '" + s + "'");
}

}  // namespace

const char* to_string(Source s) {
  switch (s) {
    case Source::kEvents:
      return "eb";
    case Source::kBlended:
      return "ef";
    default:
      return "rgb";
  }
}

SourceMask source_bit(Source s) {
  switch (s) {
    case Source::kEvents:
      return kSourceEvents;
    case Source::kBlended:
      return kSourceBlended;
    default:
      return kSourceRgb;
  }
}

Params Params::from_yaml(const config::Node& root) {
  Params p;
  p.service = config::ServiceSection::from_yaml(root.section("service"));
  p.dds = config::DdsSection::from_yaml(root.section("dds"));
  p.input.image_topic = root.section("input").get<std::string>("image_topic");
  p.processing.stats_window_frames = root.section("processing").get<int>("stats_window_frames");
  p.detector = detect::detector_from_yaml(root.section("detector"));
  const auto out = root.section("output");
  p.output.detections_topic = out.get<std::string>("detections_topic");
  p.output.source = source_from_yaml(out);
  p.output.report_path = out.get_output_path("report_path");
  return p;
}

config::Issues Params::validate() const {
  config::Issues issues;
  service.validate(issues, "service");
  dds.validate(issues, "dds");
  if (input.image_topic.empty()) issues.push_back({"input.image_topic", "expected a topic"});
  config::require_range(issues, "processing.stats_window_frames", processing.stats_window_frames,
                        16, 65536);
  for (auto& i : detector.validate()) issues.push_back(std::move(i));
  if (detector.backend == detect::DetectorParams::Kind::kOnnx &&
      detector.onnx.max_detections > static_cast<int>(kMaxDetections)) {
    issues.push_back(
        {"detector.onnx.max_detections", "expected at most " + std::to_string(kMaxDetections) +
                                             " (the capacity of one detections sample)"});
  }
  if (output.detections_topic.empty() || output.detections_topic == input.image_topic) {
    issues.push_back({"output.detections_topic", "expected a topic other than the image topic"});
  }
  config::require_writable_file(issues, "output.report_path", output.report_path);
  return issues;
}

}  // namespace evfuse::detector
