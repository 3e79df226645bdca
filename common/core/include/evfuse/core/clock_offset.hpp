#pragma once
/// @file
/// @brief Maps a device clock (camera timestamps) onto the common clock.
///
/// Each frame gives one pair (device time d, host arrival time h on the common clock). The
/// arrival is later than the capture by a transport delay that is never negative, so
/// offset = min(h - d) over a sliding window is the best estimate of the clock difference; the
/// window lets it follow slow drift. A stamp is d + offset.

#include <cstddef>
#include <deque>

#include "evfuse/core/time.hpp"

namespace evfuse {

/// @brief Sliding-window minimum of (host - device) over the last `window` samples.
class ClockOffsetEstimator {
 public:
  /// @brief Configuration.
  struct Params {
    std::size_t window = 200;  ///< Samples in the window (4 s at 50 fps).
  };

  explicit ClockOffsetEstimator(const Params& params) : p_(params) {}

  /// @brief Adds one (device time, host arrival) pair and returns the common-clock stamp of the
  /// device time with the updated offset.
  Timestamp map(Nanoseconds device, Timestamp host_arrival);
  /// @brief The current offset (host - device); zero before the first sample.
  Nanoseconds offset() const noexcept { return offset_; }
  /// @brief Forgets the history (a new device or a device clock reset).
  void reset();

 private:
  Params p_;
  std::deque<Nanoseconds> window_;  // offsets in arrival order
  std::deque<Nanoseconds> minima_;  // monotonic queue of candidate minima
  Nanoseconds offset_{0};
};

}  // namespace evfuse
