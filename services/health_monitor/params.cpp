#include "params.hpp"

namespace evfuse::health_monitor {

Params Params::from_yaml(const config::Node& root) {
  Params p;
  p.service = config::ServiceSection::from_yaml(root.section("service"));
  p.dds = config::DdsSection::from_yaml(root.section("dds"));
  const config::Node m = root.section("monitor");
  p.monitor.report_period = m.get_seconds("report_period_s");
  p.monitor.stale_after = m.get_seconds("stale_after_s");
  p.monitor.json_lines = m.get_output_path("json_lines_path");
  return p;
}

config::Issues Params::validate() const {
  config::Issues issues;
  service.validate(issues, "service");
  dds.validate(issues, "dds");
  config::require_writable_file(issues, "monitor.json_lines_path", monitor.json_lines);
  auto s = [](Nanoseconds d) { return std::chrono::duration<double>(d).count(); };
  config::require_positive(issues, "monitor.report_period_s", s(monitor.report_period));
  config::require_positive(issues, "monitor.stale_after_s", s(monitor.stale_after));
  return issues;
}

}  // namespace evfuse::health_monitor
