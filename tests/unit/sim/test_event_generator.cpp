// ESIM-style event generation: exact event counts and interpolated timestamps on known
// log-intensity ramps, refractory suppression, noise rates, determinism.

#include <gtest/gtest.h>

#include <cmath>

#include "evfuse/sim/event_generator.hpp"

namespace evfuse::sim {
namespace {

EventGenerator::Params exact_sensor() {
  EventGenerator::Params p;
  p.sensor = {4, 2};
  p.contrast_on = p.contrast_off = 0.2;
  p.contrast_sigma = 0;
  p.refractory = Microseconds{0};
  p.background_rate_hz = 0;
  p.hot_pixel_fraction = 0;
  p.log_eps = 1e-9;
  return p;
}

cv::Mat uniform(cv::Size s, double v) { return cv::Mat(s, CV_32FC1, cv::Scalar(v)); }

TEST(EventGenerator, LogRampGivesEventsAtTheInterpolatedCrossings) {
  const auto p = exact_sensor();
  EventGenerator gen(p, 7);
  const cv::Size s(p.sensor.width, p.sensor.height);
  gen.reset(uniform(s, 0.1), Microseconds{0});
  // log I rises by 1.0 over 1000 us: 5 thresholds per pixel (the start offset may add one).
  std::vector<Event> ev;
  gen.process(uniform(s, 0.1 * std::exp(1.0)), Microseconds{1000}, ev);
  ASSERT_GE(ev.size(), 5u * 8);
  ASSERT_LE(ev.size(), 6u * 8);
  for (const auto& e : ev) EXPECT_EQ(e.p, Polarity::kOn);
  // Successive events of one pixel are exactly C / slope = 200 us apart.
  std::vector<std::int64_t> t00;
  for (const auto& e : ev) {
    if (e.x == 0 && e.y == 0) t00.push_back(e.t.count());
  }
  for (std::size_t i = 1; i < t00.size(); ++i)
    EXPECT_NEAR(static_cast<double>(t00[i] - t00[i - 1]), 200, 1);
  for (std::size_t i = 1; i < ev.size(); ++i) EXPECT_LE(ev[i - 1].t, ev[i].t);
  // Going back down gives OFF events.
  std::vector<Event> down;
  gen.process(uniform(s, 0.1), Microseconds{2000}, down);
  ASSERT_GE(down.size(), 4u * 8);
  for (const auto& e : down) {
    EXPECT_EQ(e.p, Polarity::kOff);
    EXPECT_GE(e.t.count(), 1000);
    EXPECT_LT(e.t.count(), 2000);
  }
}

TEST(EventGenerator, RefractoryPeriodSuppressesCloseEvents) {
  auto p = exact_sensor();
  p.refractory = Microseconds{450};
  EventGenerator gen(p, 7);
  const cv::Size s(p.sensor.width, p.sensor.height);
  gen.reset(uniform(s, 0.1), Microseconds{0});
  std::vector<Event> ev;
  gen.process(uniform(s, 0.1 * std::exp(1.0)), Microseconds{1000}, ev);
  // 200 us apart, 450 us refractory: at most every third crossing survives.
  EXPECT_LE(ev.size(), 3u * 8);
  EXPECT_GE(ev.size(), 2u * 8);
}

TEST(EventGenerator, NoiseAndHotPixelRates) {
  auto p = exact_sensor();
  p.sensor = {200, 100};
  p.background_rate_hz = 1.0;
  p.hot_pixel_fraction = 0.001;  // 20 pixels
  p.hot_pixel_rate_hz = 500;
  EventGenerator gen(p, 11);
  const cv::Size s(p.sensor.width, p.sensor.height);
  gen.reset(uniform(s, 0.3), Microseconds{0});
  std::vector<Event> ev;
  for (int k = 1; k <= 1000; ++k) gen.process(uniform(s, 0.3), Microseconds{k * 1000}, ev);
  // 1 s: 20000 background + 20 x 500 hot = 30000 expected.
  EXPECT_NEAR(static_cast<double>(ev.size()), 30000, 600);
  for (std::size_t i = 1; i < ev.size(); ++i) ASSERT_LE(ev[i - 1].t, ev[i].t);
}

TEST(EventGenerator, SameSeedSameEvents) {
  auto p = exact_sensor();
  p.sensor = {32, 16};
  p.contrast_sigma = 0.03;
  p.background_rate_hz = 5;
  auto run = [&](std::uint64_t seed) {
    EventGenerator gen(p, seed);
    const cv::Size s(p.sensor.width, p.sensor.height);
    gen.reset(uniform(s, 0.2), Microseconds{0});
    std::vector<Event> ev;
    gen.process(uniform(s, 0.5), Microseconds{1000}, ev);
    return ev;
  };
  EXPECT_EQ(run(3), run(3));
  EXPECT_NE(run(3), run(4));
}

TEST(EventGenerator, ParamsValidate) {
  EventGenerator::Params p;
  EXPECT_TRUE(p.validate().empty());
  p.sensor = {4000, 10};
  p.contrast_sigma = 0.5;
  p.log_eps = 0;
  EXPECT_EQ(p.validate().size(), 3u);
}

}  // namespace
}  // namespace evfuse::sim
