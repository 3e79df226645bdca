#pragma once
/// @file
/// @brief health_monitor configuration (deploy/config/health_monitor.yaml).

#include <filesystem>

#include "evfuse/config/common_params.hpp"

namespace evfuse::health_monitor {

/// @brief `monitor:` section.
struct MonitorParams {
  Nanoseconds report_period{};       ///< `report_period_s`: how often the status table is logged
  Nanoseconds stale_after{};         ///< `stale_after_s`: silence after which a service is stale
  std::filesystem::path json_lines;  ///< `json_lines_path`: "" = off; else one JSON line per sample
};

/// @brief The whole file.
struct Params {
  config::ServiceSection service;
  config::DdsSection dds;
  MonitorParams monitor;

  static Params from_yaml(const config::Node& root);
  config::Issues validate() const;
};

}  // namespace evfuse::health_monitor
