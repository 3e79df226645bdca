#include "evfuse/config/common_params.hpp"

namespace evfuse::config {

ServiceSection ServiceSection::from_yaml(const Node& n) {
  ServiceSection s;
  s.name = n.get<std::string>("name");
  s.log_level = n.get<std::string>("log_level");
  const double rate = n.get<double>("health_rate_hz");
  s.health_period = rate > 0 ? seconds_to_ns(1.0 / rate) : Nanoseconds::zero();
  s.health_rate_hz = rate;
  return s;
}

void ServiceSection::validate(Issues& issues, const std::string& prefix) const {
  const bool safe = !name.empty() && name.size() <= 64 &&
                    name.find_first_not_of(
                        "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                        "0123456789_.-") == std::string::npos &&
                    name.front() != '.' && name.front() != '-';
  if (!safe) {
    issues.push_back({prefix + ".name",
                      "expected 1-64 characters of A-Z a-z 0-9 _ . - (not starting with . or -); "
                      "it names logs, health rows and lock files"});
  }
  require_one_of(issues, prefix + ".log_level", log_level,
                 {"trace", "debug", "info", "warn", "error", "critical", "off"});
  require_range(issues, prefix + ".health_rate_hz", health_rate_hz, 0.01, 100.0);
}

DdsSection DdsSection::from_yaml(const Node& n) {
  DdsSection d;
  d.domain_id = n.get<int>("domain_id");
  d.profiles_file = n.get_path("profiles_file");
  d.participant_profile = n.get<std::string>("participant_profile");
  if (n.has("realtime_priority")) d.realtime_priority = n.get<int>("realtime_priority");
  return d;
}

void DdsSection::validate(Issues& issues, const std::string& prefix) const {
  require_range(issues, prefix + ".domain_id", domain_id, 0, 232);
  require_range(issues, prefix + ".realtime_priority", realtime_priority, 0, 99);
  if (!std::filesystem::exists(profiles_file)) {
    issues.push_back({prefix + ".profiles_file", "file not found: " + profiles_file.string()});
  }
  if (participant_profile.empty()) {
    issues.push_back({prefix + ".participant_profile", "expected a profile name"});
  }
}

}  // namespace evfuse::config
