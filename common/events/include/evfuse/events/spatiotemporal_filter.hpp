#pragma once
/// @file
/// @brief The paper's spatiotemporal noise filter: an event survives when its space-time
/// neighbourhood holds at least E events.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "evfuse/config/issues.hpp"
#include "evfuse/core/event.hpp"
#include "evfuse/core/time.hpp"
#include "evfuse/events/filter.hpp"

namespace evfuse::events {

/// @brief Spatiotemporal density filter (TUMTraf Event, E = 30).
///
/// Exact definition. For the event e_i = (t_i, x_i, y_i) at stream position i, let
///   N(i) = #{ j <= i : |x_j - x_i| <= radius_x, |y_j - y_i| <= radius_y, t_j >= t_i - window }.
/// e_i survives iff N(i) >= min_events.
/// - The event itself counts (j = i is included), so min_events = 1 keeps everything.
/// - Both time bounds are inclusive: [t_i - window, t_i].
/// - The filter is causal: events later in the stream never count, even with t_j == t_i.
/// - Every on-sensor input event counts, whether it survived or not; polarity is ignored.
/// - The neighbourhood is clipped at the sensor border (nothing is counted outside).
///
/// Cost: O(radius_y) updates per event plus an O(radius_x) row sum, independent of the event
/// rate (per-pixel column counts over a sliding window, expired through a FIFO).
class SpatiotemporalFilter {
 public:
  /// @brief Configuration; keys are reported under "spatiotemporal.".
  struct Params {
    SensorSize sensor{640, 480};
    int radius_x = 2;             ///< Half width of the neighbourhood in pixels.
    int radius_y = 2;             ///< Half height of the neighbourhood in pixels.
    Microseconds window{10'000};  ///< Temporal extent rt of [t - rt, t].
    int min_events = 30;          ///< E: minimum neighbourhood count (event included).

    /// @brief Range checks: sensor non-empty, radii in [0, 32], window > 0, min_events >= 1.
    config::Issues validate() const;
  };

  /// @brief Builds the filter; `params` must validate.
  explicit SpatiotemporalFilter(const Params& params);

  /// @brief Appends the survivors of `in` to `out`; returns how many were appended.
  std::size_t process(std::span<const Event> in, std::vector<Event>& out);
  /// @brief Forgets all history.
  void reset();
  /// @brief The configuration in use.
  const Params& params() const noexcept { return params_; }

 private:
  struct Entry {
    std::int64_t t;
    std::uint32_t cell;
  };
  void grow_fifo();

  Params params_;
  std::size_t stride_ = 0;             // padded row length of counts_
  std::vector<std::uint32_t> counts_;  // vertical strip counts, padded by radius on every side
  std::vector<Entry> fifo_;            // ring buffer of counted events, power-of-two capacity
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

static_assert(EventFilter<SpatiotemporalFilter>);

}  // namespace evfuse::events
