#pragma once
/// @file
/// @brief Strong time types shared by every module: sensor time in microseconds and the common
/// clock (nanoseconds since the Unix epoch, PTP/NTP-disciplined in deployment).

#include <chrono>
#include <cstdint>

namespace evfuse {

/// @brief Event-sensor time as encoded by the camera (microseconds since the sensor's start).
using Microseconds = std::chrono::duration<std::int64_t, std::micro>;
/// @brief A duration on the common clock.
using Nanoseconds = std::chrono::nanoseconds;

/// @brief The common clock every header is stamped with (CLOCK_REALTIME, nanosecond resolution).
struct CommonClock {
  using duration = Nanoseconds;
  using rep = duration::rep;
  using period = duration::period;
  using time_point = std::chrono::time_point<CommonClock, duration>;
  static constexpr bool is_steady = false;
  /// @brief Current time on the common clock.
  static time_point now() noexcept;
};

/// @brief A point on the common clock.
using Timestamp = CommonClock::time_point;

/// @brief Nanoseconds since the epoch, for wire formats.
constexpr std::uint64_t to_wire_ns(Timestamp t) noexcept {
  return static_cast<std::uint64_t>(t.time_since_epoch().count());
}

/// @brief Inverse of to_wire_ns().
constexpr Timestamp from_wire_ns(std::uint64_t ns) noexcept {
  return Timestamp{Nanoseconds{static_cast<std::int64_t>(ns)}};
}

/// @brief Converts a floating-point number of seconds (as written in YAML) to nanoseconds.
constexpr Nanoseconds seconds_to_ns(double seconds) noexcept {
  return std::chrono::duration_cast<Nanoseconds>(std::chrono::duration<double>(seconds));
}

}  // namespace evfuse
