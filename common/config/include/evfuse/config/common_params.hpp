#pragma once
/// @file
/// @brief The `service:` and `dds:` sections every service's YAML file starts with.

#include <filesystem>
#include <string>

#include "evfuse/config/document.hpp"
#include "evfuse/core/time.hpp"

namespace evfuse::config {

/// @brief `service:` — identity, logging and health reporting of one process.
struct ServiceSection {
  std::string name;             ///< Instance name reported on evfuse/health.
  std::string log_level;        ///< trace|debug|info|warn|error|critical|off
  double health_rate_hz = 0;    ///< Rate of evfuse/health samples, Hz (`health_rate_hz`).
  Nanoseconds health_period{};  ///< 1 / health_rate_hz.

  static ServiceSection from_yaml(const Node& n);
  void validate(Issues& issues, const std::string& prefix) const;
};

/// @brief `dds:` — which Fast DDS domain, XML profile file and participant profile to use.
struct DdsSection {
  int domain_id = 0;
  std::filesystem::path profiles_file;  ///< Relative paths resolve against the YAML file.
  std::string participant_profile;
  /// SCHED_FIFO priority (1..99) of the participant's own threads (receive, events), so that
  /// samples are received and stamped on time on a busy machine; 0 (default): normal scheduling.
  int realtime_priority = 0;

  static DdsSection from_yaml(const Node& n);
  void validate(Issues& issues, const std::string& prefix) const;
};

}  // namespace evfuse::config
