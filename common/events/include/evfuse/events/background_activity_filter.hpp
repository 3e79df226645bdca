#pragma once
/// @file
/// @brief Background-activity (nearest-neighbour correlation) filter.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "evfuse/config/issues.hpp"
#include "evfuse/core/event.hpp"
#include "evfuse/core/time.hpp"
#include "evfuse/events/filter.hpp"

namespace evfuse::events {

/// @brief Keeps an event when one of its 8 neighbours fired recently.
///
/// Exact definition: e_i = (t_i, x_i, y_i) is kept iff some earlier event e_j (j < i in stream
/// order) lies at one of the 8 pixels with max(|x_j - x_i|, |y_j - y_i|) == 1 and
/// t_i - t_j <= max_dt (inclusive). The pixel itself does not support its own events, so an
/// isolated hot pixel is removed. Every on-sensor input event gives support, kept or not;
/// polarity is ignored.
class BackgroundActivityFilter {
 public:
  /// @brief Configuration; keys are reported under "background_activity.".
  struct Params {
    SensorSize sensor{640, 480};
    Microseconds max_dt{2'000};  ///< Support window.

    /// @brief Range checks: sensor non-empty, max_dt > 0.
    config::Issues validate() const;
  };

  /// @brief Builds the filter; `params` must validate.
  explicit BackgroundActivityFilter(const Params& params);

  /// @brief Appends the kept events of `in` to `out`; returns how many were appended.
  std::size_t process(std::span<const Event> in, std::vector<Event>& out);
  /// @brief Forgets all history.
  void reset();
  /// @brief The configuration in use.
  const Params& params() const noexcept { return params_; }

 private:
  Params params_;
  std::size_t stride_ = 0;
  // support_[cell] = latest time at which a neighbour of that pixel fired (padded by 1).
  std::vector<std::int64_t> support_;
};

static_assert(EventFilter<BackgroundActivityFilter>);

}  // namespace evfuse::events
