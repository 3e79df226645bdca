// Throughput of the evfuse::events algorithms on a synthetic 640x480 roadside scene.
// items_per_second = input events per second (Mev/s = items_per_second / 1e6).
//
// Scene (0.2 s of sensor time): six vehicles (textured rectangles with ON leading and OFF
// trailing edges) crossing the view, four street lights blinking at 100 Hz, and background
// activity. density 1 ~ 9 Mev/s (busy scene, 2 Hz/pixel noise); density 3 ~ 27 Mev/s, close to
// the sensor's 30 Mev/s ceiling (three times the edge events and noise). Events arrive in
// packets of 8192, as from the camera driver; each iteration resets the algorithm and replays
// the stream.

#include <algorithm>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include <benchmark/benchmark.h>

#include "evfuse/events/events.hpp"

namespace {

using evfuse::Event;
using evfuse::Microseconds;
using evfuse::Polarity;
using evfuse::SensorSize;
namespace ev = evfuse::events;

constexpr SensorSize kSensor{640, 480};
constexpr std::int64_t kDuration = 200'000;
constexpr std::size_t kPacket = 8192;

Event make(std::int64_t t, int x, int y, Polarity p) {
  return Event{Microseconds{t}, static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), p};
}

std::vector<Event> make_scene(int density) {
  std::mt19937 rng(1);
  std::vector<Event> v;
  v.reserve(static_cast<std::size_t>(density) * 2'000'000);
  std::uniform_int_distribution<int> jitter(0, 400);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  // Vehicles: x0, y, w, h, speed px/ms (negative = leftwards).
  struct Car {
    double x0;
    int y, w, h;
    double speed;
  };
  const Car cars[] = {{-100, 300, 120, 60, 2.5}, {700, 340, 140, 70, -3.0},
                      {100, 250, 80, 40, 1.5},   {600, 200, 60, 30, -1.2},
                      {-50, 380, 160, 80, 3.5},  {300, 150, 50, 25, 0.8}};
  for (std::int64_t t_ms = 0; t_ms < kDuration / 1000; ++t_ms) {
    for (const Car& c : cars) {
      const double x = c.x0 + c.speed * static_cast<double>(t_ms);
      const int lead = static_cast<int>(c.speed > 0 ? x + c.w : x);
      const int trail = static_cast<int>(c.speed > 0 ? x : x + c.w);
      const int step = static_cast<int>(std::max(1.0, std::abs(c.speed)));
      for (int y = c.y; y < c.y + c.h; ++y) {
        for (int k = 0; k < step; ++k) {
          const int xl = lead + (c.speed > 0 ? k : -k);
          const int xt = trail + (c.speed > 0 ? k : -k);
          for (int n = 0; n < 3 * density; ++n) {
            if (xl >= 0 && xl < kSensor.width)
              v.push_back(make(t_ms * 1000 + jitter(rng), xl, y, Polarity::kOn));
            if (xt >= 0 && xt < kSensor.width)
              v.push_back(make(t_ms * 1000 + jitter(rng), xt, y, Polarity::kOff));
          }
        }
        // Interior texture.
        for (int n = 0; n < density * c.w / 8; ++n) {
          const int xi = static_cast<int>(x) + static_cast<int>(u01(rng) * c.w);
          if (xi >= 0 && xi < kSensor.width)
            v.push_back(make(static_cast<std::int64_t>(t_ms) * 1000 + jitter(rng) * 2, xi, y,
                             u01(rng) < 0.5 ? Polarity::kOn : Polarity::kOff));
        }
      }
    }
  }
  // Street lights, 100 Hz.
  const int lights[][2] = {{50, 40}, {200, 30}, {420, 35}, {580, 50}};
  for (std::int64_t t0 = 0; t0 < kDuration; t0 += 10'000) {
    for (const auto& l : lights) {
      for (int y = l[1]; y < l[1] + 20; ++y) {
        for (int x = l[0]; x < l[0] + 20; ++x) {
          for (int n = 0; n < 3; ++n) {
            v.push_back(make(t0 + jitter(rng), x, y, Polarity::kOn));
            v.push_back(make(t0 + 5000 + jitter(rng), x, y, Polarity::kOff));
          }
        }
      }
    }
  }
  // Background activity: 2 Hz per pixel per density step.
  std::uniform_int_distribution<std::int64_t> dt(0, kDuration - 1);
  std::uniform_int_distribution<int> dx(0, kSensor.width - 1), dy(0, kSensor.height - 1);
  const std::size_t n_noise = static_cast<std::size_t>(kSensor.width) * kSensor.height * 2 *
                              static_cast<std::size_t>(density) * kDuration / 1'000'000;
  for (std::size_t i = 0; i < n_noise; ++i) {
    v.push_back(make(dt(rng), dx(rng), dy(rng), u01(rng) < 0.5 ? Polarity::kOn : Polarity::kOff));
  }
  std::stable_sort(v.begin(), v.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
  return v;
}

const std::vector<Event>& scene(int density = 1) {
  static const std::vector<Event> typical = make_scene(1);
  if (density == 1) return typical;
  static const std::vector<Event> peak = make_scene(3);
  return peak;
}

template <class Filter>
void run_filter(benchmark::State& state, const typename Filter::Params& params) {
  const std::vector<Event>& in = scene(static_cast<int>(state.range(0)));
  Filter f(params);
  std::vector<Event> out;
  out.reserve(kPacket);
  std::size_t kept = 0;
  for (auto _ : state) {
    f.reset();
    kept = 0;
    for (std::size_t i = 0; i < in.size(); i += kPacket) {
      out.clear();
      kept +=
          f.process(std::span<const Event>(in).subspan(i, std::min(kPacket, in.size() - i)), out);
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * in.size()));
  state.counters["kept_frac"] = static_cast<double>(kept) / static_cast<double>(in.size());
  state.counters["input_Mev_per_s_of_sensor_time"] =
      static_cast<double>(in.size()) / static_cast<double>(kDuration);
}

void BM_Spatiotemporal(benchmark::State& state) {
  ev::SpatiotemporalFilter::Params p;
  p.sensor = kSensor;
  p.radius_x = p.radius_y = static_cast<int>(state.range(1));
  p.window = Microseconds{10'000};
  p.min_events = 30;
  run_filter<ev::SpatiotemporalFilter>(state, p);
}
BENCHMARK(BM_Spatiotemporal)
    ->ArgNames({"density", "radius"})
    ->ArgsProduct({{1, 3}, {1, 2, 3}})
    ->Unit(benchmark::kMillisecond);

void BM_BackgroundActivity(benchmark::State& state) {
  ev::BackgroundActivityFilter::Params p;
  p.sensor = kSensor;
  run_filter<ev::BackgroundActivityFilter>(state, p);
}
BENCHMARK(BM_BackgroundActivity)->ArgName("density")->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond);

void BM_Refractory(benchmark::State& state) {
  ev::RefractoryFilter::Params p;
  p.sensor = kSensor;
  run_filter<ev::RefractoryFilter>(state, p);
}
BENCHMARK(BM_Refractory)->ArgName("density")->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond);

void BM_AntiFlicker(benchmark::State& state) {
  ev::AntiFlickerFilter::Params p;
  p.sensor = kSensor;
  p.block_size = static_cast<int>(state.range(1));
  run_filter<ev::AntiFlickerFilter>(state, p);
}
BENCHMARK(BM_AntiFlicker)
    ->ArgNames({"density", "block"})
    ->ArgsProduct({{1, 3}, {1, 2}})
    ->Unit(benchmark::kMillisecond);

void BM_Roi(benchmark::State& state) {
  ev::RoiFilter::Params p;
  p.sensor = kSensor;
  p.rects = {{0, 120, 640, 360}, {200, 0, 100, 120}};
  run_filter<ev::RoiFilter>(state, p);
}
BENCHMARK(BM_Roi)->ArgName("density")->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond);

// Accumulation: frame kind, frame period in us (window 5 ms), density.
void BM_Accumulate(benchmark::State& state) {
  const std::vector<Event>& in = scene(static_cast<int>(state.range(2)));
  ev::Accumulator::Params p;
  p.sensor = kSensor;
  p.kind = static_cast<ev::FrameKind>(state.range(0));
  p.period = Microseconds{state.range(1)};
  std::vector<ev::Frame> frames;
  std::size_t n_frames = 0;
  ev::Accumulator acc(p);
  // One untimed pass grows the event buffer to its steady-state capacity (first-touch page
  // faults are very slow on some VMs and a long-running service pays them once).
  for (std::size_t i = 0; i < in.size(); i += kPacket) {
    frames.clear();
    acc.push(std::span<const Event>(in).subspan(i, std::min(kPacket, in.size() - i)), frames);
  }
  for (auto _ : state) {
    acc.reset();  // keeps the buffer's capacity, as a long-running service would
    n_frames = 0;
    for (std::size_t i = 0; i < in.size(); i += kPacket) {
      frames.clear();
      n_frames +=
          acc.push(std::span<const Event>(in).subspan(i, std::min(kPacket, in.size() - i)), frames);
    }
    benchmark::DoNotOptimize(frames.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * in.size()));
  state.counters["frames"] = static_cast<double>(n_frames);
}
BENCHMARK(BM_Accumulate)
    ->ArgNames({"kind", "period_us", "density"})
    ->Args({0, 33'333, 1})  // polarity, 30 Hz (RGB rate)
    ->Args({0, 33'333, 3})
    ->Args({0, 5'000, 3})   // polarity, back-to-back 5 ms windows: every event rendered once
    ->Args({1, 33'333, 3})  // binary + dilate + median, 30 Hz
    ->Args({2, 33'333, 3})  // time surface, 30 Hz
    ->Unit(benchmark::kMillisecond);

// Warping one polarity frame into a 1920x1200 RGB image (items = frames).
void BM_WarpFrame(benchmark::State& state) {
  ev::EventAligner::Params p;
  p.event_size = kSensor;
  p.rgb_size = cv::Size(1920, 1200);
  p.camera_matrix = cv::Matx33d(600, 0, 320, 0, 600, 240, 0, 0, 1);
  p.distortion = {-0.2, 0.05, 0, 0, 0};
  p.transform = cv::Matx33d(2.9, 0.05, 20, -0.04, 2.8, 10, 1e-5, 2e-5, 1);
  const ev::EventAligner aligner(p);
  cv::Mat frame;
  ev::render_polarity(ev::events_in_window(scene(), Microseconds{100'000}, Microseconds{5'000}),
                      kSensor, frame);
  cv::Mat out;
  for (auto _ : state) {
    aligner.warp(frame, out);
    benchmark::DoNotOptimize(out.data);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_WarpFrame)->Unit(benchmark::kMillisecond);

void BM_MapEvents(benchmark::State& state) {
  ev::EventAligner::Params p;
  p.event_size = kSensor;
  p.rgb_size = cv::Size(1920, 1200);
  p.transform = cv::Matx33d(3, 0, 0, 0, 2.5, 0, 0, 0, 1);
  const ev::EventAligner aligner(p);
  const std::vector<Event>& in = scene();
  std::vector<cv::Point2f> pts;
  for (auto _ : state) {
    aligner.map_events(in, pts);
    benchmark::DoNotOptimize(pts.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * in.size()));
}
BENCHMARK(BM_MapEvents)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
