#include "params.hpp"

#include "evfuse/calib/config.hpp"

namespace evfuse::calibration {

namespace {

double seconds(Nanoseconds d) { return std::chrono::duration<double>(d).count(); }

Mode mode_from(const config::Node& n, std::string_view key) {
  const auto s = n.get<std::string>(key);
  if (s == "once") return Mode::kOnce;
  if (s == "periodic") return Mode::kPeriodic;
  if (s == "on_demand") return Mode::kOnDemand;
  n.fail(key, "expected once | periodic | on_demand, got '" + s + "'");
}

calib::CalibrationParams algorithm_from(const config::Node& n, std::filesystem::path& file) {
  file = n.get_path("config");
  auto cfg = config::load<calib::CalibrationConfig>(file);
  if (!cfg) throw config::ConfigError(cfg.error().message);
  return cfg->params;
}

MonitorParams monitor_from(const config::Node& n) {
  MonitorParams m;
  m.enabled = n.get<bool>("enabled");
  m.period = n.get_seconds("period_s");
  m.frames = n.get<int>("frames");
  m.tolerance_px = n.get<double>("tolerance_px");
  m.drift_ratio = n.get<double>("drift_ratio");
  m.confirm = n.get<int>("confirm");
  m.recalibrate_on_drift = n.get<bool>("recalibrate_on_drift");
  return m;
}

void validate_monitor(const MonitorParams& m, config::Issues& issues) {
  config::require_range(issues, "monitor.period_s", seconds(m.period), 0.1, 3600);
  config::require_range(issues, "monitor.frames", m.frames, 1, 50);
  config::require_range(issues, "monitor.tolerance_px", m.tolerance_px, 0.5, 50);
  config::require_range(issues, "monitor.drift_ratio", m.drift_ratio, 0.01, 0.99);
  config::require_range(issues, "monitor.confirm", m.confirm, 1, 100);
}

}  // namespace

std::string_view to_string(Mode m) {
  switch (m) {
    case Mode::kOnce:
      return "once";
    case Mode::kPeriodic:
      return "periodic";
    case Mode::kOnDemand:
      return "on_demand";
  }
  return "?";
}

Params Params::from_yaml(const config::Node& root) {
  Params p;
  p.service = config::ServiceSection::from_yaml(root.section("service"));
  p.dds = config::DdsSection::from_yaml(root.section("dds"));
  p.algorithm = algorithm_from(root.section("algorithm"), p.algorithm_file);
  const auto in = root.section("input");
  p.input = {in.get<std::string>("rgb_topic"), in.get<std::string>("events_topic"),
             in.get_seconds("rgb_time_offset_s")};
  const auto s = root.section("schedule");
  p.schedule = {mode_from(s, "mode"), s.get_seconds("window_s"), s.get<double>("max_fps"),
                s.get_seconds("period_s")};
  p.max_error_px = root.section("acceptance").get<double>("max_error_px");
  p.monitor = monitor_from(root.section("monitor"));
  const auto out = root.section("output");
  p.output = {out.get<std::string>("topic"), out.get<std::uint32_t>("sensor_id"), {}};
  p.output.result_path = out.get_output_path("result_path");
  return p;
}

config::Issues Params::validate() const {
  config::Issues issues;
  service.validate(issues, "service");
  dds.validate(issues, "dds");
  if (input.rgb_topic.empty()) issues.push_back({"input.rgb_topic", "expected a topic"});
  if (input.events_topic.empty()) issues.push_back({"input.events_topic", "expected a topic"});
  config::require_range(issues, "input.rgb_time_offset_s", seconds(input.rgb_time_offset), -10, 10);
  config::require_range(issues, "schedule.window_s", seconds(schedule.window), 0.2, 60);
  config::require_range(issues, "schedule.max_fps", schedule.max_fps, 1, 200);
  config::require_range(issues, "schedule.period_s", seconds(schedule.period), 1, 86400);
  config::require_memory(issues, "schedule.window_s",
                         seconds(schedule.window) * schedule.max_fps * 1920.0 * 1200.0 * 3.0,
                         "window_s x max_fps x 6.9 MB per 1920x1200 BGR frame");
  if (schedule.mode == Mode::kPeriodic && schedule.period < schedule.window) {
    issues.push_back({"schedule.period_s", "expected a period >= schedule.window_s"});
  }
  config::require_range(issues, "acceptance.max_error_px", max_error_px, 0.01, 100);
  validate_monitor(monitor, issues);
  if (output.topic.empty()) issues.push_back({"output.topic", "expected a topic"});
  config::require_writable_file(issues, "output.result_path", output.result_path);
  return issues;
}

}  // namespace evfuse::calibration
