#pragma once
/// @file
/// @brief Conventions shared by every event filter of evfuse::events.
///
/// A filter is a small class constructed from its `Params` struct. `process(in, out)` appends the
/// surviving events of `in` to `out` (never clears it, so callers reuse one buffer) and returns
/// how many it appended. Events must arrive in non-decreasing time order; the filter keeps its
/// state across calls, so a stream split into packets of any sizes gives exactly the same output
/// as the unsplit stream. After a time discontinuity (sensor restart), call `reset()`.
/// Events outside the configured sensor are always dropped.

#include <concepts>
#include <cstddef>
#include <span>
#include <vector>

#include "evfuse/core/event.hpp"

namespace evfuse::events {

/// @brief What every filter of this library provides.
template <class F>
concept EventFilter = requires(F f, std::span<const Event> in, std::vector<Event>& out) {
  { f.process(in, out) } -> std::same_as<std::size_t>;
  f.reset();
};

/// @brief True when (x, y) lies on the sensor.
constexpr bool on_sensor(const Event& e, SensorSize s) noexcept {
  return e.x < s.width && e.y < s.height;
}

}  // namespace evfuse::events
