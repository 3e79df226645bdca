#pragma once
/// @file
/// @brief Common clock <-> event sensor time, from the (stamp_ns, t_begin_us) pairs of the event
/// packets: piecewise linear between anchors, so a replay at any speed maps exactly.

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "evfuse/core/time.hpp"

namespace evfuse {

/// @brief Anchors (common-clock ns, sensor us) at least `spacing` of sensor time apart.
class TimeMap {
 public:
  /// @brief Keeps at most `max_anchors` anchors spaced >= `spacing` plus the newest pair.
  explicit TimeMap(Microseconds spacing = Microseconds(100'000), std::size_t max_anchors = 1200)
      : spacing_(spacing), max_anchors_(max_anchors) {}

  /// @brief Adds a packet's header stamp and sensor start time; ignored (false) unless both
  /// grow.
  bool add(std::uint64_t stamp_ns, Microseconds t);
  /// @brief Sensor time of a common-clock stamp; nullopt before the first packet.
  std::optional<Microseconds> to_sensor(std::uint64_t stamp_ns) const;
  /// @brief Common-clock stamp of a sensor time (the inverse mapping); nullopt before the first
  /// packet.
  std::optional<std::uint64_t> to_common(Microseconds t) const;
  /// @brief Stamp of the newest packet (0 before the first).
  std::uint64_t newest_stamp() const { return newest_ ? newest_->stamp_ns : 0; }
  /// @brief Forgets everything (the sensor timeline restarted).
  void reset();

 private:
  struct Anchor {
    std::uint64_t stamp_ns;
    std::int64_t t_us;
  };
  std::vector<Anchor> points() const;

  Microseconds spacing_;
  std::size_t max_anchors_;
  std::deque<Anchor> anchors_;
  std::optional<Anchor> newest_;
};

}  // namespace evfuse
