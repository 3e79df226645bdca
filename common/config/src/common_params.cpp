#include "evfuse/config/common_params.hpp"

namespace evfuse::config {

ServiceSection ServiceSection::from_yaml(const Node& n) {
  ServiceSection s;
  s.name = n.get<std::string>("name");
  s.log_level = n.get<std::string>("log_level");
  s.health_period = n.get_seconds("health_period_s");
  return s;
}

void ServiceSection::validate(Issues& issues, const std::string& prefix) const {
  if (name.empty()) issues.push_back({prefix + ".name", "expected a non-empty name"});
  require_one_of(issues, prefix + ".log_level", log_level,
                 {"trace", "debug", "info", "warn", "error", "critical", "off"});
  require_positive(issues, prefix + ".health_period_s",
                   std::chrono::duration<double>(health_period).count());
}

DdsSection DdsSection::from_yaml(const Node& n) {
  DdsSection d;
  d.domain_id = n.get<int>("domain_id");
  d.profiles_file = n.get_path("profiles_file");
  d.participant_profile = n.get<std::string>("participant_profile");
  return d;
}

void DdsSection::validate(Issues& issues, const std::string& prefix) const {
  require_range(issues, prefix + ".domain_id", domain_id, 0, 232);
  if (!std::filesystem::exists(profiles_file)) {
    issues.push_back({prefix + ".profiles_file", "file not found: " + profiles_file.string()});
  }
  if (participant_profile.empty()) {
    issues.push_back({prefix + ".participant_profile", "expected a profile name"});
  }
}

}  // namespace evfuse::config
