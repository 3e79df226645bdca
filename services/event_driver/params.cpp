#include "params.hpp"

#include "evfuse/events/config.hpp"
#include "evfuse/io/event_source.hpp"

namespace evfuse::event_driver {

namespace {

SourceParams source_from_yaml(const config::Node& n) {
  SourceParams s;
  s.kind = n.get<std::string>("kind");
  s.path = n.get_path("path");
  const auto format = n.get<std::string>("format");
  if (format != "auto") {
    s.format = io::parse_format(format);
    if (!s.format)
      n.fail("format", "expected auto, evt2, evt21, evt3, dat or csv, got '" + format + "'");
  }
  s.geometry = {n.get<std::uint16_t>("width"), n.get<std::uint16_t>("height")};
  s.speed = n.get<double>("speed");
  s.loop = n.get<bool>("loop");
  s.start_at = Timestamp{n.get_seconds("start_at_unix_s")};
  s.chunk_bytes = n.get<std::size_t>("chunk_bytes");
  s.sensor_id = n.get<std::uint32_t>("sensor_id");
  return s;
}

OutputParams output_from_yaml(const config::Node& n) {
  OutputParams o;
  o.packet_duration = std::chrono::duration_cast<Microseconds>(n.get_seconds("packet_duration_s"));
  o.max_events = n.get<std::size_t>("max_events");
  o.events_topic = n.get<std::string>("events_topic");
  o.triggers_topic = n.get<std::string>("triggers_topic");
  o.wait_for_subscribers = n.get_seconds("wait_for_subscribers_s");
  o.match_settle = n.get_seconds("match_settle_s");
  o.recreate_writer_after = n.get_seconds("recreate_writer_after_s");
  return o;
}

}  // namespace

Params Params::from_yaml(const config::Node& root) {
  Params p;
  p.service = config::ServiceSection::from_yaml(root.section("service"));
  p.dds = config::DdsSection::from_yaml(root.section("dds"));
  p.source = source_from_yaml(root.section("source"));
  p.output = output_from_yaml(root.section("output"));
  p.time_guard = events::time_guard_from_yaml(root.section("time_guard"));
  const auto af = root.section("anti_flicker");
  // The geometry is known once the file is open; validate with the configured or a VGA one.
  const SensorSize g = p.source.geometry.width > 0 ? p.source.geometry : SensorSize{640, 480};
  const bool enabled = af.get<bool>("enabled");
  auto af_params = events::anti_flicker_from_yaml(af, g);
  if (enabled) p.anti_flicker = af_params;
  return p;
}

config::Issues Params::validate() const {
  config::Issues issues;
  service.validate(issues, "service");
  dds.validate(issues, "dds");
  if (source.kind == "camera") {
    issues.push_back({"source.kind",
                      "live cameras need OpenEB / Metavision HAL, which this build does not have; "
                      "use 'file'"});
  } else {
    config::require_one_of(issues, "source.kind", source.kind, {"file"});
  }
  if (!std::filesystem::exists(source.path)) {
    issues.push_back({"source.path", "file not found: " + source.path.string()});
  }
  config::require_range(issues, "source.speed", source.speed, 0, 1000);
  config::require_start_time(issues, "source.start_at_unix_s", source.start_at);
  if (source.start_at.time_since_epoch().count() > 0 && !(source.speed > 0)) {
    issues.push_back({"source.start_at_unix_s", "a shared start needs speed > 0"});
  }
  config::require_range(issues, "source.chunk_bytes", static_cast<double>(source.chunk_bytes), 64,
                        16 << 20);
  config::require_range(issues, "output.packet_duration_s",
                        static_cast<double>(output.packet_duration.count()) / 1e6, 1e-5, 1.0);
  config::require_range(issues, "output.max_events", static_cast<double>(output.max_events), 1,
                        65536);
  config::require_range(issues, "output.wait_for_subscribers_s",
                        std::chrono::duration<double>(output.wait_for_subscribers).count(), 0,
                        3600);
  config::require_range(issues, "output.match_settle_s",
                        std::chrono::duration<double>(output.match_settle).count(), 0, 10);
  config::require_range(issues, "output.recreate_writer_after_s",
                        std::chrono::duration<double>(output.recreate_writer_after).count(), 0, 60);
  if (output.events_topic.empty()) issues.push_back({"output.events_topic", "expected a topic"});
  if (output.triggers_topic.empty()) {
    issues.push_back({"output.triggers_topic", "expected a topic"});
  }
  for (const auto& i : time_guard.validate()) issues.push_back(i);
  if (anti_flicker) {
    for (const auto& i : anti_flicker->validate()) issues.push_back(i);
  }
  return issues;
}

config::Issues Params::preflight() const {
  auto src = io::FileEventSource::open({source.path, source.format, source.geometry, false, 4096});
  if (!src) return {{"source.path", src.error().message}};
  return {};
}

}  // namespace evfuse::event_driver
