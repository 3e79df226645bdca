#pragma once
/// @file
/// @brief TimeGuard: makes a decoded stream's sensor time non-decreasing and rejects implausible
/// jumps, which come from corrupt time words (a bad EVT TIME_HIGH would otherwise stall a
/// real-time replay for hours and break every algorithm that needs ordered time).

#include <cstdint>
#include <span>
#include <vector>

#include "evfuse/config/issues.hpp"
#include "evfuse/core/event.hpp"

namespace evfuse::events {

/// @brief Rules against the newest accepted time h (after the current timeline offset):
/// - t in [h - clamp_back, h + max_jump]: accepted (t < h is clamped to h: sensors step back a
///   little; counted in `clamped`);
/// - otherwise (a jump either way): held. A corrupt time word affects only the events up to the
///   next time word (64 us in EVT 2.0, 4 ms in EVT 3.0), so when an event near h arrives first the
///   held run is dropped (`rejected`). A held run that is itself ordered and spans `confirm`
///   of sensor time is a real discontinuity: a forward gap is kept as it is; a backward restart
///   shifts the rest of the stream (`offset`) so that output time stays non-decreasing.
class TimeGuard {
 public:
  struct Params {
    Microseconds clamp_back{1000};
    Microseconds max_jump{500'000};
    Microseconds confirm{20'000};
    config::Issues validate() const;
  };
  struct Stats {
    std::uint64_t clamped = 0, rejected = 0, gaps = 0, restarts = 0;
  };

  explicit TimeGuard(const Params& params);
  /// @brief Appends the accepted events to `out` (held events may come out in a later call).
  std::size_t process(std::span<const Event> in, std::vector<Event>& out);
  const Stats& stats() const { return stats_; }
  /// @brief Events dropped as corrupt.
  std::uint64_t dropped() const { return stats_.rejected; }
  /// @brief Current shift added to input times (non-zero after a backward restart).
  Microseconds offset() const { return offset_; }

 private:
  bool near_horizon(Microseconds t) const;
  void accept(Event e, std::vector<Event>& out);
  void hold(const Event& e, std::vector<Event>& out);
  void reject_held();

  Params params_;
  Stats stats_;
  bool started_ = false;
  Microseconds horizon_{};
  Microseconds offset_{};
  std::vector<Event> held_;  // input times (without offset)
};

}  // namespace evfuse::events
