// Anti-flicker and spatiotemporal filtering of a scene with known structure: a street light
// blinking at 100 Hz (or 120 Hz), a bar moving across the sensor once, and background noise.

#include "evfuse/events/anti_flicker_filter.hpp"

#include <random>

#include <gtest/gtest.h>

#include "evfuse/events/roi_filter.hpp"
#include "evfuse/events/spatiotemporal_filter.hpp"
#include "synthetic.hpp"

namespace evfuse::events {
namespace {

using testing::ev;

constexpr SensorSize kSensor{640, 480};
constexpr PixelRect kLight{100, 100, 16, 16};
constexpr PixelRect kBarPath{200, 200, 320, 200};  // x 200..519, y 200..399
constexpr std::int64_t kDuration = 3'000'000;      // 3 s

struct Scene {
  std::vector<Event> events;
  std::size_t flicker = 0, edge = 0, noise = 0;
};

enum class Kind { kFlicker, kEdge, kNoise };
Kind kind_of(const Event& e) {
  if (kLight.contains(e.x, e.y)) return Kind::kFlicker;
  if (kBarPath.contains(e.x, e.y)) return Kind::kEdge;
  return Kind::kNoise;
}

// flicker_hz: blink frequency of the light (twice the mains frequency).
Scene make_scene(double flicker_hz, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> jitter(-300, 300);
  std::uniform_int_distribution<int> burst(0, 2000);
  std::uniform_int_distribution<int> count(2, 4);
  Scene s;
  // The light: every period an ON burst at the start of the rising half and an OFF burst at
  // the start of the falling half, per pixel with its own jitter.
  const double period = 1e6 / flicker_hz;
  for (int k = 0; k * period < static_cast<double>(kDuration); ++k) {
    const auto t0 = static_cast<std::int64_t>(k * period) + 1000;
    for (int y = kLight.y; y < kLight.y + kLight.height; ++y) {
      for (int x = kLight.x; x < kLight.x + kLight.width; ++x) {
        const std::int64_t on = t0 + jitter(rng) + 300;
        const std::int64_t off = on + static_cast<std::int64_t>(period / 2);
        for (int n = count(rng); n > 0; --n) s.events.push_back(ev(on + burst(rng) / 4, x, y));
        for (int n = count(rng); n > 0; --n) {
          s.events.push_back(ev(off + burst(rng) / 4, x, y, Polarity::kOff));
        }
      }
    }
  }
  // A bright bar 20 px wide moving right at 5000 px/s: each pixel sees an ON burst when the
  // leading edge passes and an OFF burst 4 ms later when the trailing edge passes.
  for (int x = kBarPath.x; x < kBarPath.x + kBarPath.width; ++x) {
    const std::int64_t tc = 500'000 + (x - kBarPath.x) * 200;
    for (int y = kBarPath.y; y < kBarPath.y + kBarPath.height; ++y) {
      for (int n = 0; n < 4; ++n) s.events.push_back(ev(tc + burst(rng) / 8, x, y));
      for (int n = 0; n < 4; ++n) {
        s.events.push_back(ev(tc + 4000 + burst(rng) / 8, x, y, Polarity::kOff));
      }
    }
  }
  // Background activity: 0.5 Hz per pixel, outside the light and the bar's path.
  std::uniform_int_distribution<std::int64_t> dt(0, kDuration);
  std::uniform_int_distribution<int> dx(0, kSensor.width - 1), dy(0, kSensor.height - 1), dp(0, 1);
  const std::size_t n_noise = static_cast<std::size_t>(kSensor.width) * kSensor.height * 3 / 2;
  for (std::size_t i = 0; i < n_noise; ++i) {
    const Event e = ev(dt(rng), dx(rng), dy(rng), dp(rng) ? Polarity::kOn : Polarity::kOff);
    if (kind_of(e) == Kind::kNoise) s.events.push_back(e);
  }
  testing::sort_by_time(s.events);
  for (const Event& e : s.events) {
    switch (kind_of(e)) {
      case Kind::kFlicker:
        ++s.flicker;
        break;
      case Kind::kEdge:
        ++s.edge;
        break;
      case Kind::kNoise:
        ++s.noise;
        break;
    }
  }
  return s;
}

struct Counts {
  std::size_t flicker = 0, edge = 0, noise = 0;
};
Counts count(const std::vector<Event>& v) {
  Counts c;
  for (const Event& e : v) {
    switch (kind_of(e)) {
      case Kind::kFlicker:
        ++c.flicker;
        break;
      case Kind::kEdge:
        ++c.edge;
        break;
      case Kind::kNoise:
        ++c.noise;
        break;
    }
  }
  return c;
}

SpatiotemporalFilter::Params stf_params() {
  SpatiotemporalFilter::Params p;
  p.sensor = kSensor;
  p.radius_x = 2;
  p.radius_y = 2;
  p.window = Microseconds{10'000};
  p.min_events = 30;  // the paper's E
  return p;
}

class FlickerScene : public ::testing::TestWithParam<double> {};

TEST_P(FlickerScene, FlickerRemovedEdgeKept) {
  const Scene scene = make_scene(GetParam(), 5);
  ASSERT_GT(scene.flicker, 100'000U);
  ASSERT_GT(scene.edge, 100'000U);
  ASSERT_GT(scene.noise, 100'000U);

  AntiFlickerFilter::Params ap;
  ap.sensor = kSensor;
  ASSERT_TRUE(ap.validate().empty());
  AntiFlickerFilter anti_flicker(ap);
  std::vector<Event> deflickered;
  anti_flicker.process(scene.events, deflickered);
  const Counts a = count(deflickered);
  // The first confirm_periods cycles (2 of 300 or 360) pass, nothing later.
  EXPECT_LE(static_cast<double>(a.flicker), 0.01 * static_cast<double>(scene.flicker));
  // The bar passes each pixel once: never classified as flicker. Noise neither.
  EXPECT_EQ(a.edge, scene.edge);
  EXPECT_GE(static_cast<double>(a.noise), 0.999 * static_cast<double>(scene.noise));
  EXPECT_TRUE(anti_flicker.is_flickering(kLight.x + 3, kLight.y + 5));
  EXPECT_FALSE(anti_flicker.is_flickering(300, 300));

  SpatiotemporalFilter stf(stf_params());
  std::vector<Event> clean;
  stf.process(deflickered, clean);
  const Counts c = count(clean);
  EXPECT_LE(static_cast<double>(c.flicker), 0.01 * static_cast<double>(scene.flicker));
  EXPECT_GE(static_cast<double>(c.edge), 0.95 * static_cast<double>(scene.edge));
  EXPECT_LE(static_cast<double>(c.noise), 0.01 * static_cast<double>(scene.noise));
  RecordProperty("flicker_kept", std::to_string(c.flicker) + "/" + std::to_string(scene.flicker));
  RecordProperty("edge_kept", std::to_string(c.edge) + "/" + std::to_string(scene.edge));
  RecordProperty("noise_kept", std::to_string(c.noise) + "/" + std::to_string(scene.noise));
  std::printf("flicker %zu/%zu  edge %zu/%zu  noise %zu/%zu kept\n", c.flicker, scene.flicker,
              c.edge, scene.edge, c.noise, scene.noise);

  // Same outcome when the stream arrives in packets.
  testing::expect_split_invariant<AntiFlickerFilter>(ap, scene.events);
}

INSTANTIATE_TEST_SUITE_P(MainsFrequencies, FlickerScene, ::testing::Values(100.0, 120.0));

TEST(AntiFlickerFilter, ConfiguredBandAndOutOfBand) {
  // A 60 Hz blinker is only removed when a band covers it.
  std::vector<Event> in;
  for (std::int64_t t = 0; t < 1'000'000; t += 16'667) {
    in.push_back(ev(t, 3, 3));
    in.push_back(ev(t + 8000, 3, 3, Polarity::kOff));
  }
  AntiFlickerFilter::Params p;
  p.sensor = {8, 8};
  std::vector<Event> out;
  AntiFlickerFilter(p).process(in, out);
  EXPECT_EQ(out.size(), in.size());
  p.band_min_hz = 55;
  p.band_max_hz = 65;
  out.clear();
  AntiFlickerFilter(p).process(in, out);
  EXPECT_EQ(out.size(), 4U);  // two full cycles pass before confirmation
}

TEST(AntiFlickerFilter, StopsRemovingWhenTheLightStops) {
  AntiFlickerFilter::Params p;
  p.sensor = {8, 8};
  AntiFlickerFilter f(p);
  std::vector<Event> in;
  for (std::int64_t t = 0; t < 100'000; t += 10'000) {
    in.push_back(ev(t, 1, 1));
    in.push_back(ev(t + 5000, 1, 1, Polarity::kOff));
  }
  std::vector<Event> out;
  f.process(in, out);
  EXPECT_EQ(out.size(), 4U);
  EXPECT_TRUE(f.is_flickering(1, 1));
  // 100 ms later an edge passes the same pixel: the stale classification has expired.
  out.clear();
  const std::vector<Event> edge{ev(200'000, 1, 1), ev(200'100, 1, 1),
                                ev(204'000, 1, 1, Polarity::kOff)};
  f.process(edge, out);
  EXPECT_EQ(out.size(), 3U);
}

TEST(AntiFlickerFilter, JitterInsideABurstIsMerged) {
  // ON, OFF, ON within the same burst (0.5 ms apart) must not break the period estimate.
  AntiFlickerFilter::Params p;
  p.sensor = {8, 8};
  std::vector<Event> in;
  for (std::int64_t t = 0; t < 200'000; t += 10'000) {
    in.push_back(ev(t, 2, 2));
    in.push_back(ev(t + 300, 2, 2, Polarity::kOff));
    in.push_back(ev(t + 800, 2, 2));
    in.push_back(ev(t + 5000, 2, 2, Polarity::kOff));
  }
  std::vector<Event> out;
  AntiFlickerFilter(p).process(in, out);
  EXPECT_EQ(out.size(), 8U);
}

}  // namespace
}  // namespace evfuse::events
