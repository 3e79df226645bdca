#pragma once
/// @file
/// @brief YAML readers of evfuse_events: the `filters:`, `accumulation:`, `time_guard:` and
/// `anti_flicker:` maps of the service files (deploy/config/*.yaml).
///
/// Every key is required; a missing key, a wrong type or an unknown enum value throws
/// config::ConfigError ("file:line: key 'k': ..."). Range checks are left to the Params'
/// validate().

#include "evfuse/config/document.hpp"
#include "evfuse/core/event.hpp"
#include "evfuse/events/accumulator.hpp"
#include "evfuse/events/anti_flicker_filter.hpp"
#include "evfuse/events/filter_chain.hpp"
#include "evfuse/events/time_guard.hpp"

namespace evfuse::events {

/// @brief Reads the `filters:` section (each filter a map with `enabled`), for `sensor`.
FilterChainParams filter_chain_from_yaml(const config::Node& filters, SensorSize sensor);

/// @brief Reads an `accumulation:` map: kind, window_s, frame_rate_hz (0 = requested times only),
/// skip_empty, tau_s, signed_polarity.
Accumulator::Params accumulator_from_yaml(const config::Node& n, SensorSize sensor);

/// @brief Reads a `time_guard:` map: clamp_back_s, max_jump_s, confirm_s.
TimeGuard::Params time_guard_from_yaml(const config::Node& n);

/// @brief Reads an `anti_flicker:` map (without `enabled`).
AntiFlickerFilter::Params anti_flicker_from_yaml(const config::Node& n, SensorSize sensor);

}  // namespace evfuse::events
