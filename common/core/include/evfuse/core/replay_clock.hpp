#pragma once
/// @file
/// @brief Maps recorded sensor time onto the common clock for replay at a speed factor.

#include <chrono>
#include <optional>

#include "evfuse/core/time.hpp"

namespace evfuse {

/// @brief Sensor time t maps to origin + (t - t0) / speed. Speed 0 means "as fast as possible":
/// nothing is ever due later than now, and stamps are taken when a sample is sent.
class ReplayClock {
 public:
  explicit ReplayClock(double speed) : speed_(speed) {}

  /// @brief Anchors sensor time `t0` at common-clock time `origin` (steady time `steady_origin`).
  void start(Microseconds t0, Timestamp origin,
             std::chrono::steady_clock::time_point steady_origin) {
    t0_ = t0;
    origin_ = origin;
    steady_origin_ = steady_origin;
    started_ = true;
  }
  /// @brief Anchors recording time 0 at common-clock time `start` (a shared start lets several
  /// replaying processes stay aligned); samples before that wait until it is due.
  void start_at(Timestamp start, Timestamp now, std::chrono::steady_clock::time_point steady_now) {
    this->start(Microseconds{0}, start, steady_now + (start - now));
  }
  bool started() const { return started_; }
  bool as_fast_as_possible() const { return speed_ <= 0; }

  /// @brief Common-clock stamp of sensor time t (speed 0: `now`).
  Timestamp stamp(Microseconds t, Timestamp now) const {
    return as_fast_as_possible() ? now : origin_ + scaled(t);
  }
  /// @brief Steady-clock time at which sensor time t is due; nullopt when never waited for.
  std::optional<std::chrono::steady_clock::time_point> due(Microseconds t) const {
    if (as_fast_as_possible()) return std::nullopt;
    return steady_origin_ + scaled(t);
  }

 private:
  Nanoseconds scaled(Microseconds t) const {
    return std::chrono::duration_cast<Nanoseconds>(
        std::chrono::duration<double, std::micro>(static_cast<double>((t - t0_).count()) / speed_));
  }

  double speed_;
  bool started_ = false;
  Microseconds t0_{};
  Timestamp origin_{};
  std::chrono::steady_clock::time_point steady_origin_{};
};

}  // namespace evfuse
