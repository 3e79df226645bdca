#pragma once
/// @file
/// @brief The JSON form of one evfuse/health sample (a line of the monitor's JSON-lines file).

#include <nlohmann/json.hpp>

#include "evfuse/wire/health.hpp"

namespace evfuse::health_monitor {

/// @brief JSON object with the same field names as the IDL type (stamp_ns from the header).
nlohmann::json to_json(const wire::HealthReport& s);

}  // namespace evfuse::health_monitor
