#pragma once
/// @file
/// @brief Refractory filter: at most one kept event per pixel per refractory period.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "evfuse/config/issues.hpp"
#include "evfuse/core/event.hpp"
#include "evfuse/core/time.hpp"
#include "evfuse/events/filter.hpp"

namespace evfuse::events {

/// @brief Drops the events of a pixel that follow its last kept event too closely.
///
/// Exact definition: an event at pixel (x, y) and time t is kept iff the pixel has no kept event
/// yet or t - t_kept >= period, where t_kept is the time of the pixel's last kept event. So with
/// period = 1 ms, events at 0, 0.5, 1.0, 1.7, 2.0 ms keep 0, 1.0 and 2.0. Polarity is ignored.
class RefractoryFilter {
 public:
  /// @brief Configuration; keys are reported under "refractory.".
  struct Params {
    SensorSize sensor{640, 480};
    Microseconds period{1'000};  ///< Refractory period after a kept event.

    /// @brief Range checks: sensor non-empty, period > 0.
    config::Issues validate() const;
  };

  /// @brief Builds the filter; `params` must validate.
  explicit RefractoryFilter(const Params& params);

  /// @brief Appends the kept events of `in` to `out`; returns how many were appended.
  std::size_t process(std::span<const Event> in, std::vector<Event>& out);
  /// @brief Forgets all history.
  void reset();
  /// @brief The configuration in use.
  const Params& params() const noexcept { return params_; }

 private:
  Params params_;
  std::vector<std::int64_t> last_kept_;
};

static_assert(EventFilter<RefractoryFilter>);

}  // namespace evfuse::events
