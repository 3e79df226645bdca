#pragma once
// Internal helpers shared by the Params::validate() implementations.

#include <chrono>
#include <stdexcept>
#include <string>

#include "evfuse/config/issues.hpp"
#include "evfuse/core/event.hpp"
#include "evfuse/core/time.hpp"

namespace evfuse::events::detail {

// `key` names the SensorSize itself, e.g. "spatiotemporal.sensor".
inline void require_sensor(config::Issues& issues, const std::string& key, SensorSize s) {
  if (s.width == 0) issues.push_back({key + ".width", "expected a width > 0"});
  if (s.height == 0) issues.push_back({key + ".height", "expected a height > 0"});
}

inline double to_seconds(Microseconds d) { return std::chrono::duration<double>(d).count(); }

/// Throws std::invalid_argument naming the first issue; constructors call it.
inline void throw_if_invalid(const config::Issues& issues) {
  if (!issues.empty()) {
    throw std::invalid_argument("key '" + issues.front().key + "': " + issues.front().message);
  }
}

}  // namespace evfuse::events::detail
