// Event statistics: counts, ON/OFF ratio, and the 100 Hz share of the event-rate spectrum.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "evfuse/sim/event_stats.hpp"

namespace evfuse::sim {
namespace {

TEST(EventStats, PureHundredHertzIsAllInTheBand) {
  std::vector<double> x(2000);
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = 50 + 20 * std::cos(2 * M_PI * 100 * static_cast<double>(i) / 1000);
  double peak = 0;
  EXPECT_GT(band_power_fraction(x, 1000, 95, 105, 2, 500, &peak), 0.99);
  EXPECT_NEAR(peak, 100, 0.5);
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 1);
  for (auto& v : x) v = 50 + n(rng);
  EXPECT_LT(band_power_fraction(x, 1000, 95, 105, 2, 500), 0.06);
  EXPECT_LT(band_power_fraction(x, 1000, 99, 101, 2, 500), 0.015);
  std::fill(x.begin(), x.end(), 3.0);
  EXPECT_EQ(band_power_fraction(x, 1000, 95, 105, 2, 500), 0);
}

TEST(EventStats, CountsRatesAndFlicker) {
  EventStatsAccumulator acc(Microseconds{0}, Microseconds{1'000'000});
  std::vector<Event> ev;
  // A flickering source: bursts of ON in the first half of each 10 ms period, OFF in the second.
  for (std::int64_t t = 0; t < 1'000'000; t += 100) {
    const bool on = (t % 10'000) < 5'000;
    const int n = 5;
    for (int k = 0; k < n; ++k)
      ev.push_back({Microseconds{t}, 1, 1, on ? Polarity::kOn : Polarity::kOff});
  }
  acc.add(ev);
  const EventStats s = acc.finish();
  EXPECT_EQ(s.events, ev.size());
  EXPECT_EQ(s.on + s.off, s.events);
  EXPECT_DOUBLE_EQ(s.duration_s, 1.0);
  EXPECT_DOUBLE_EQ(s.events_per_s, static_cast<double>(ev.size()));
  EXPECT_NEAR(s.on_off_ratio, 1.0, 1e-9);
  // The signed rate is a 100 Hz square wave: 8 / pi^2 of its power at the fundamental.
  EXPECT_NEAR(s.flicker_fraction, 8 / (M_PI * M_PI), 0.03);
  EXPECT_NEAR(s.peak_hz, 100, 0.5);
}

}  // namespace
}  // namespace evfuse::sim
