#pragma once
/// @file
/// @brief Summary statistics of an event stream: rate, ON/OFF ratio and the share of the
/// signed event-rate power at the 100 Hz mains flicker.
///
/// Flicker measure: the signed rate r(t) = (ON - OFF events) per 1 ms bin follows dL/dt, the
/// change of log intensity, so a lamp flickering at 100 Hz puts its power at 100 Hz (the
/// unsigned rate would put it at 200 Hz, since every cycle has an ON and an OFF burst).

#include <cstdint>
#include <span>
#include <vector>

#include "evfuse/core/event.hpp"
#include "evfuse/core/time.hpp"

namespace evfuse::sim {

/// @brief Figures of one stream.
struct EventStats {
  std::uint64_t events = 0;
  std::uint64_t on = 0;
  std::uint64_t off = 0;
  double duration_s = 0;        ///< Of the histogram span.
  double events_per_s = 0;      ///< events / duration_s.
  double on_off_ratio = 0;      ///< on / off (0 when off = 0).
  double flicker_fraction = 0;  ///< Share of the signed-rate power in 99..101 Hz (see below).
  double peak_hz = 0;           ///< Strongest signed-rate component in 2..500 Hz.
};

/// @brief Share of the power of `signal` (sampled at `sample_hz`, mean removed) that lies in
/// [f_lo, f_hi], relative to the power in [f_min, f_max]; 0 for a constant signal. Also returns
/// the frequency of the largest component in [f_min, f_max] in `peak_hz` when not null.
double band_power_fraction(std::span<const double> signal, double sample_hz, double f_lo,
                           double f_hi, double f_min, double f_max, double* peak_hz = nullptr);

/// @brief Accumulates a 1 ms signed event-rate histogram over [begin, end) and the counts.
class EventStatsAccumulator {
 public:
  /// @brief Histogram span; events outside it are counted but not binned.
  EventStatsAccumulator(Microseconds begin, Microseconds end);
  /// @brief Adds events (any order).
  void add(std::span<const Event> events);
  /// @brief The figures: flicker_fraction = power in 99..101 Hz / power in 2..500 Hz of the
  /// 1 ms-binned signed rate. Mains flicker is a line at exactly 100 Hz (close to 1 when it
  /// dominates); white noise gives about 0.004; traffic spreads its power (edges crossing pixel
  /// columns at their speed in px/s), so the narrow band keeps it out.
  EventStats finish() const;

 private:
  Microseconds begin_;
  std::vector<double> bins_;
  std::uint64_t on_ = 0, off_ = 0;
};

}  // namespace evfuse::sim
