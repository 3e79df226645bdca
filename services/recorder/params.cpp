#include "recorder/params.hpp"

#include <set>

#include "evfuse/config/issues.hpp"

namespace evfuse::recorder {

Params Params::from_yaml(const config::Node& root) {
  Params p;
  p.service = config::ServiceSection::from_yaml(root.section("service"));
  p.dds = config::DdsSection::from_yaml(root.section("dds"));
  p.topics = root.section("input").get_list<std::string>("topics");
  const auto out = root.section("output");
  p.output.path = out.get_output_path("path");
  p.output.timestamped = out.get<bool>("timestamped");
  p.output.split_bytes = out.get<std::uint64_t>("split_bytes");
  p.output.split_duration = out.get_seconds("split_duration_s");
  p.compression = out.get<std::string>("compression");
  if (auto c = io::mcap::parse_compression(p.compression)) p.output.writer.compression = c.value();
  p.output.writer.zstd_level = out.get<int>("zstd_level");
  p.output.writer.chunk_size = out.get<std::uint64_t>("chunk_bytes");
  p.output.writer.sync_chunks = out.get<bool>("sync_chunks");
  p.output.queue_bytes = out.get<std::uint64_t>("queue_bytes");
  p.report_path = out.get_output_path("report_path");
  return p;
}

config::Issues Params::validate() const {
  config::Issues issues;
  service.validate(issues, "service");
  dds.validate(issues, "dds");
  std::set<std::string> seen;
  for (const std::string& t : topics) {
    if (t.empty() || !seen.insert(t.substr(0, t.rfind(':'))).second) {
      issues.push_back({"input.topics", "'" + t + "': expected distinct non-empty topics"});
    }
  }
  if (output.path.empty() || output.path.extension() != ".mcap") {
    issues.push_back({"output.path", "expected a file name ending in .mcap"});
  }
  if (output.split_bytes != 0 && output.split_bytes < (1u << 20)) {
    issues.push_back({"output.split_bytes", "expected 0 (never) or at least 1048576 bytes"});
  }
  config::require_range(issues, "output.split_duration_s",
                        std::chrono::duration<double>(output.split_duration).count(), 0, 1e6);
  config::require_one_of(issues, "output.compression", compression, {"zstd", "none"});
  config::require_range(issues, "output.zstd_level", output.writer.zstd_level, -7, 19);
  config::require_range(issues, "output.chunk_bytes", static_cast<double>(output.writer.chunk_size),
                        4096, 256.0 * (1 << 20));
  config::require_range(issues, "output.queue_bytes", static_cast<double>(output.queue_bytes),
                        16.0 * (1 << 20), 64.0 * (1ull << 30));
  config::require_memory(issues, "output.queue_bytes", static_cast<double>(output.queue_bytes),
                         "queue_bytes");
  config::require_writable_file(issues, "output.report_path", report_path);
  return issues;
}

}  // namespace evfuse::recorder
