#include "params.hpp"

#include "evfuse/vision/config.hpp"
#include "evfuse/wire/topics.hpp"

namespace evfuse::motion {

Params Params::from_yaml(const config::Node& root) {
  Params p;
  p.service = config::ServiceSection::from_yaml(root.section("service"));
  p.dds = config::DdsSection::from_yaml(root.section("dds"));
  const auto in = root.section("input");
  p.input = {in.get<std::string>("image_topic"), in.get<int>("width"), in.get<int>("height"),
             in.get<bool>("skip_stale")};
  p.processing.opencv_threads = root.section("processing").get<int>("opencv_threads");
  p.motion = vision::motion_from_yaml(root.section("motion"));
  const auto out = root.section("output");
  p.output.mask_topic = out.get<std::string>("mask_topic");
  p.output.difference_topic = out.get<std::string>("difference_topic");
  p.output.sensor_id = out.get<std::uint32_t>("sensor_id");
  p.output.report_path = out.get_output_path("report_path");
  return p;
}

config::Issues Params::validate() const {
  config::Issues issues;
  service.validate(issues, "service");
  dds.validate(issues, "dds");
  config::require_writable_file(issues, "output.report_path", output.report_path);
  if (input.image_topic.empty()) issues.push_back({"input.image_topic", "expected a topic"});
  config::require_range(issues, "input.width", input.width, 1, 16384);
  config::require_range(issues, "input.height", input.height, 1, 16384);
  if (static_cast<double>(input.width) * input.height > static_cast<double>(wire::kImageMaxBytes)) {
    issues.push_back(
        {"input.width", "expected width x height <= " + std::to_string(wire::kImageMaxBytes) +
                            " (the mask must fit an Image)"});
  }
  config::require_range(issues, "processing.opencv_threads", processing.opencv_threads, 0, 64);
  for (const auto& i : motion.validate()) issues.push_back(i);
  if (output.mask_topic.empty()) issues.push_back({"output.mask_topic", "expected a topic"});
  if (output.difference_topic == output.mask_topic ||
      output.difference_topic == input.image_topic) {
    issues.push_back({"output.difference_topic",
                      "expected \"\" (off) or a topic other than the mask and image topics"});
  }
  return issues;
}

}  // namespace evfuse::motion
