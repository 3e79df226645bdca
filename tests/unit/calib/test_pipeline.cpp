#include <unistd.h>

#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "evfuse/calib/config.hpp"
#include "evfuse/calib/pipeline.hpp"
#include "evfuse/io/reader.hpp"
#include "evfuse/sim/simulator.hpp"
#include "evfuse/vision/frame_source.hpp"

namespace evfuse::calib {
namespace {

const std::filesystem::path kConfig = EVFUSE_SOURCE_DIR "/deploy/config/calibration_algorithm.yaml";

CalibrationParams default_params() {
  auto cfg = config::load<CalibrationConfig>(kConfig);
  if (!cfg) throw std::runtime_error(cfg.error().message);
  return cfg->params;
}

std::vector<Event> read_events(const std::filesystem::path& file) {
  io::EventFileReader r;
  EXPECT_TRUE(r.open(file).ok());
  std::vector<Event> ev;
  std::vector<TriggerEvent> tr;
  while (r.read_next(ev, tr).value() > 0) {
  }
  return ev;
}

TEST(CalibrationPipeline, DefaultConfigFileIsValid) {
  auto cfg = config::load<CalibrationConfig>(kConfig);
  ASSERT_TRUE(cfg.ok()) << cfg.error().message;
  EXPECT_EQ(cfg->params.clusters.mode, MatchMode::kClusters);
  EXPECT_EQ(cfg->params.event_edges.window.count(), 5000);
  EXPECT_EQ(cfg->params.rgb_edges.motion.mask.threshold, 10);
  EXPECT_DOUBLE_EQ(cfg->params.rgb_edges.motion.camera.c_px, 0.5);
}

// A short simulated day scene (several objects, shadows, camera shake) at half size.
TEST(CalibrationPipeline, CalibratesASimulatedScene) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("evfuse-calib-test-" + std::to_string(getpid()));
  sim::SimParams sp;
  sp.scene.duration_s = 1.2;
  sp.scene.seed = 3;
  sp.rgb_size = {960, 600};
  sp.event_size = {320, 240};
  sp.shake_px = 1.0;
  auto sim = sim::simulate(sp, dir);
  ASSERT_TRUE(sim.ok()) << sim.error().message;
  const auto events = read_events(dir / "events.raw");
  ASSERT_GT(events.size(), 1000u);
  auto src = vision::open_frame_source({dir / "rgb", dir / "rgb_timestamps.csv", 0});
  ASSERT_TRUE(src.ok()) << src.error().message;
  CalibrationParams p = default_params();
  p.clusters.event.eps = 6;  // half-size images
  p.clusters.rgb.eps = 15;
  CalibrationPipeline pipe(p, {320, 240}, src.value()->size());
  pipe.set_events(events);
  vision::RecordedFrame f;
  while (src.value()->next(f)) pipe.add_frame(f.image, f.t);
  const CalibrationResult r = pipe.finish();
  std::filesystem::remove_all(dir);
  ASSERT_EQ(r.status, CalibStatus::kOk) << r.message;
  const auto edge = compare_transforms(r.edge_transform, sim->transform, {320, 240});
  const auto final = compare_transforms(r.transform, sim->transform, {320, 240});
  EXPECT_LT(edge.mean_px, 8.0);
  EXPECT_TRUE(r.refined) << r.photometric.reason;
  EXPECT_LT(final.mean_px, 1.0) << "edge chain " << edge.mean_px;
  EXPECT_GT(r.pairs_used, 100);
}

// Synthetic frames: `moving` = a square moves 3 px per frame, else the frame never changes.
void feed_square(CalibrationPipeline& pipe, bool moving, int frames) {
  for (int i = 0; i < frames; ++i) {
    cv::Mat img(480, 640, CV_8UC1, cv::Scalar(60));
    cv::rectangle(img, cv::Rect(100 + (moving ? 3 * i : 0), 100, 20, 20), cv::Scalar(220),
                  cv::FILLED);
    pipe.add_frame(img, Microseconds{20'000 * (i + 1)});
  }
}

std::vector<Event> square_events(int frames) {
  // The outline of a 10 x 10 px square moving 1.5 px per frame, in the 4 ms before each frame.
  std::vector<Event> ev;
  for (int i = 0; i < frames; ++i) {
    const int x0 = 50 + static_cast<int>(1.5 * i), y0 = 50;
    for (int k = 0; k < 10; ++k) {
      const Microseconds t{20'000 * (i + 1) - 4000 + 100 * k};
      const int xs[4] = {x0 + k, x0 + k, x0, x0 + 9};
      const int ys[4] = {y0, y0 + 9, y0 + k, y0 + k};
      for (int s = 0; s < 4; ++s) {
        ev.push_back({t, static_cast<std::uint16_t>(xs[s]), static_cast<std::uint16_t>(ys[s]),
                      Polarity::kOn});
      }
    }
  }
  return ev;
}

TEST(CalibrationPipeline, DegenerateInputsEndWithAStatus) {
  const CalibrationParams p = default_params();
  {
    CalibrationPipeline pipe(p, {320, 240}, 20);
    feed_square(pipe, true, 20);
    const auto r = pipe.finish();
    EXPECT_EQ(r.status, CalibStatus::kNoEvents) << r.message;
  }
  {
    const auto ev = square_events(20);
    CalibrationPipeline pipe(p, {320, 240}, 20);
    pipe.set_events(ev);
    feed_square(pipe, false, 20);
    const auto r = pipe.finish();
    EXPECT_EQ(r.status, CalibStatus::kNoMotion) << r.message;
  }
  {
    // Everything in one small cluster: never presented as a good transform.
    const auto ev = square_events(20);
    CalibrationPipeline pipe(p, {320, 240}, 20);
    pipe.set_events(ev);
    feed_square(pipe, true, 20);
    const auto r = pipe.finish();
    EXPECT_NE(r.status, CalibStatus::kOk) << r.message;
    EXPECT_FALSE(r.message.empty());
  }
  {
    CalibrationPipeline pipe(p, {320, 240}, 2);
    feed_square(pipe, true, 2);
    EXPECT_EQ(pipe.finish().status, CalibStatus::kNoFrames);
  }
}

}  // namespace
}  // namespace evfuse::calib
