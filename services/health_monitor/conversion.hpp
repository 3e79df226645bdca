#pragma once
/// @file
/// @brief evfuse/health IDL sample -> the monitor's domain record and its JSON form.

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "evfuse/core/time.hpp"
#include "evfuse/msg/HealthPubSubTypes.h"

namespace evfuse::health_monitor {

/// @brief One service's last reported status.
struct ServiceStatus {
  std::string service;
  std::string state;
  Timestamp stamp{};
  double rate_hz = 0;
  double latency_p50_ms = 0;
  double latency_p99_ms = 0;
  std::uint64_t processed = 0, drops = 0, errors = 0, overwritten = 0;
  std::string detail;  ///< service-specific counters
};

/// @brief Converts a received sample.
ServiceStatus from_msg(const msg::ServiceHealth& m);
/// @brief JSON object with the same field names as the IDL type.
nlohmann::json to_json(const ServiceStatus& s);

}  // namespace evfuse::health_monitor
