// evfuse_sim end to end on short runs of the three scenes: the output layout, events that decode
// without errors on the RGB time base, labels that validate as OpenLABEL, events inside every
// moving object's L-EB box, the 100 Hz flicker only in night-lit, and determinism.

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "sim_test_util.hpp"

namespace evfuse::sim {
namespace {

using test::TempDir;

struct SceneRun {
  std::unique_ptr<TempDir> dir;
  SimSummary summary;
  test::Decoded decoded;
  io::LabelFile rgb, eb;
};

class ThreeScenes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    for (Illumination i : {Illumination::kDay, Illumination::kNightLit, Illumination::kNightDark}) {
      SimParams p = test::small_params(i, 1.0, 5);
      p.rgb_size = {480, 300};
      SceneRun r;
      r.dir = std::make_unique<TempDir>("scene-" + std::string(to_string(i)));
      auto s = simulate(p, r.dir->path);
      ASSERT_TRUE(s.ok()) << s.error().message;
      r.summary = s.value();
      r.decoded = test::decode(r.dir->path / "events.raw");
      auto rgb = io::read_openlabel(r.dir->path / "labels_rgb.json");
      auto eb = io::read_openlabel(r.dir->path / "labels_eb.json");
      ASSERT_TRUE(rgb.ok()) << rgb.error().message;
      ASSERT_TRUE(eb.ok()) << eb.error().message;
      r.rgb = rgb.value();
      r.eb = eb.value();
      runs_->emplace(i, std::move(r));
    }
  }
  static void TearDownTestSuite() { runs_->clear(); }
  static const SceneRun& run(Illumination i) { return runs_->at(i); }
  static std::map<Illumination, SceneRun>* runs_;
};
std::map<Illumination, SceneRun>* ThreeScenes::runs_ = new std::map<Illumination, SceneRun>;

TEST_F(ThreeScenes, WritesTheDocumentedLayout) {
  for (const auto& [scene, r] : *runs_) {
    const auto& d = r.dir->path;
    for (const char* f : {"events.raw", "rgb_timestamps.csv", "calibration_gt.yaml",
                          "labels_rgb.json", "labels_eb.json"})
      EXPECT_TRUE(std::filesystem::is_regular_file(d / f)) << f;
    std::string header;
    const auto rows = test::read_timestamps(d / "rgb_timestamps.csv", &header);
    EXPECT_EQ(header, "frame,t_us");
    ASSERT_EQ(rows.size(), 25u);
    EXPECT_EQ(r.summary.frames, 25);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      EXPECT_EQ(rows[i].first, test::frame_file(i));
      EXPECT_EQ(rows[i].second, 20000 + static_cast<std::int64_t>(i) * 40000);
      const cv::Mat img = cv::imread((d / "rgb" / rows[i].first).string(), cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(img.empty()) << rows[i].first;
      EXPECT_EQ(img.cols, 480);
      EXPECT_EQ(img.rows, 300);
      EXPECT_EQ(img.type(), CV_8UC3);
    }
    EXPECT_EQ(r.rgb.frames.size(), 25u);
    EXPECT_EQ(r.eb.frames.size(), 25u);
    EXPECT_EQ(r.rgb.coordinate_frame, "rgb_pixels");
    EXPECT_EQ(r.eb.coordinate_frame, "event_pixels");
    EXPECT_EQ(r.eb.image_width, 640);
  }
}

TEST_F(ThreeScenes, EventsDecodeWithoutErrorsOnTheFrameTimeBase) {
  for (const auto& [scene, r] : *runs_) {
    const auto& ev = r.decoded.events;
    EXPECT_EQ(r.decoded.errors, 0u);
    EXPECT_EQ(r.decoded.geometry, (SensorSize{640, 480}));
    ASSERT_EQ(ev.size(), r.summary.events.events) << to_string(scene);
    ASSERT_FALSE(ev.empty());
    EXPECT_GE(ev.front().t.count(), 0);
    EXPECT_LT(ev.back().t.count(), 1'020'000);
    std::uint64_t on = 0;
    for (std::size_t i = 0; i < ev.size(); ++i) {
      if (i > 0) {
        ASSERT_LE(ev[i - 1].t, ev[i].t);
      }
      on += ev[i].p == Polarity::kOn;
    }
    EXPECT_EQ(on, r.summary.events.on);
  }
}

TEST_F(ThreeScenes, LabelsFollowTheConventions) {
  for (const auto& [scene, r] : *runs_) {
    std::size_t parked = 0, moving_rgb = 0;
    const std::set<std::string> classes{"PEDESTRIAN", "BICYCLE", "CAR",    "MOTORCYCLE",
                                        "BUS",        "TRUCK",   "TRAILER"};
    for (const auto& f : r.rgb.frames) {
      for (const auto& o : f.objects) {
        EXPECT_TRUE(classes.count(o.type)) << o.type;
        EXPECT_EQ(o.sensor_id, "sim_rgb_camera");
        EXPECT_GE(o.box.x_center - o.box.width / 2, -0.5 - 1e-9);
        EXPECT_LE(o.box.x_center + o.box.width / 2, 479.5 + 1e-9);
        parked += !o.moving;
        moving_rgb += o.moving;
      }
    }
    std::size_t moving_eb = 0;
    for (const auto& f : r.eb.frames) {
      for (const auto& o : f.objects) {
        EXPECT_TRUE(o.moving);
        EXPECT_EQ(o.sensor_id, "sim_event_camera");
        ++moving_eb;
      }
    }
    EXPECT_GT(parked, 25u) << "parked and standing objects are in L-RGB";
    EXPECT_GT(moving_rgb, 25u);
    EXPECT_GT(moving_eb, 25u);
    EXPECT_EQ(moving_eb, r.summary.eb_boxes);
  }
}

/// Events with t in [t - 2.5 ms, t + 2.5 ms) inside each unoccluded moving box (all scenes).
TEST_F(ThreeScenes, EveryMovingObjectProducesEventsInsideItsBox) {
  for (const auto& [scene, r] : *runs_) {
    int boxes = 0, with_events = 0;
    for (const auto& f : r.eb.frames) {
      const auto ev =
          test::window(r.decoded.events, f.t - Microseconds{2500}, f.t + Microseconds{2500});
      for (const auto& o : f.objects) {
        if (o.occlusion_ratio > 0.5) continue;
        ++boxes;
        int n = 0;
        for (const auto& e : ev) n += test::inside(o.box, e.x, e.y);
        with_events += n > 0;
        EXPECT_GT(n, 0) << to_string(scene) << " frame " << f.index << " " << o.name;
      }
    }
    EXPECT_GT(boxes, 25) << to_string(scene);
    EXPECT_EQ(with_events, boxes) << to_string(scene);
  }
}

TEST_F(ThreeScenes, FlickerAt100HzOnlyWhereStreetLightsAreOn) {
  const auto& day = run(Illumination::kDay).summary.events;
  const auto& lit = run(Illumination::kNightLit).summary.events;
  const auto& dark = run(Illumination::kNightDark).summary.events;
  EXPECT_GT(lit.flicker_fraction, 0.5);
  EXPECT_NEAR(lit.peak_hz, 100, 1.5);
  EXPECT_LT(day.flicker_fraction, 0.1);
  EXPECT_LT(dark.flicker_fraction, 0.1);
  // The same from the decoded file.
  for (const auto& [scene, r] : *runs_) {
    EventStatsAccumulator acc(Microseconds{0}, Microseconds{1'020'000});
    acc.add(r.decoded.events);
    EXPECT_DOUBLE_EQ(acc.finish().flicker_fraction, r.summary.events.flicker_fraction);
  }
}

TEST(Simulator, SameSeedGivesByteIdenticalOutput) {
  auto run = [](std::uint64_t seed, const std::string& tag) {
    auto dir = std::make_unique<TempDir>(tag);
    SimParams p = test::small_params(Illumination::kNightLit, 0.2, seed);
    p.rgb_size = {320, 200};
    p.event_size = {320, 240};
    p.shake_px = 1.5;
    EXPECT_TRUE(simulate(p, dir->path).ok());
    return dir;
  };
  const auto a = run(9, "det-a"), b = run(9, "det-b"), c = run(10, "det-c");
  for (const char* f : {"events.raw", "rgb/000000.png", "rgb/000004.png", "labels_rgb.json",
                        "labels_eb.json", "rgb_shake.csv", "calibration_gt.yaml"}) {
    const auto x = test::read_bytes(a->path / f);
    EXPECT_FALSE(x.empty()) << f;
    EXPECT_EQ(x, test::read_bytes(b->path / f)) << f;
  }
  EXPECT_NE(test::read_bytes(a->path / "events.raw"), test::read_bytes(c->path / "events.raw"));
  EXPECT_NE(test::read_bytes(a->path / "rgb/000000.png"),
            test::read_bytes(c->path / "rgb/000000.png"));
}

TEST(Simulator, ShakeMovesTheRgbCameraAndItsLabelsOnly) {
  auto run = [](double shake, const std::string& tag) {
    auto dir = std::make_unique<TempDir>(tag);
    SimParams p = test::small_params(Illumination::kDay, 0.2, 2);
    p.rgb_size = {320, 200};
    p.event_size = {320, 240};
    p.shake_px = shake;
    EXPECT_TRUE(simulate(p, dir->path).ok());
    return dir;
  };
  const auto still = run(0, "still"), shaken = run(2, "shaken");
  EXPECT_EQ(test::read_bytes(still->path / "events.raw"),
            test::read_bytes(shaken->path / "events.raw"));
  EXPECT_EQ(test::read_bytes(still->path / "labels_eb.json"),
            test::read_bytes(shaken->path / "labels_eb.json"));
  EXPECT_FALSE(std::filesystem::exists(still->path / "rgb_shake.csv"));
  std::ifstream csv(shaken->path / "rgb_shake.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "frame,dx_px,dy_px");
  const auto a = io::read_openlabel(still->path / "labels_rgb.json").value();
  const auto b = io::read_openlabel(shaken->path / "labels_rgb.json").value();
  double max_shift = 0;
  int compared = 0;
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    ASSERT_TRUE(std::getline(csv, line));
    const auto c1 = line.find(',');
    const auto c2 = line.find(',', c1 + 1);
    const double dx = std::stod(line.substr(c1 + 1, c2 - c1 - 1));
    const double dy = std::stod(line.substr(c2 + 1));
    EXPECT_LE(std::hypot(dx, dy), 2 * std::sqrt(2.0) + 1e-9);
    max_shift = std::max(max_shift, std::hypot(dx, dy));
    // Boxes well inside the image move by exactly the shake.
    for (const auto& o : a.frames[i].objects) {
      for (const auto& q : b.frames[i].objects) {
        if (q.uid != o.uid || o.box.x_center - o.box.width / 2 < 5 ||
            o.box.x_center + o.box.width / 2 > 314 || o.box.y_center - o.box.height / 2 < 5 ||
            o.box.y_center + o.box.height / 2 > 194)
          continue;
        EXPECT_NEAR(q.box.x_center - o.box.x_center, dx, 1e-6) << o.name;
        EXPECT_NEAR(q.box.y_center - o.box.y_center, dy, 1e-6) << o.name;
        ++compared;
      }
    }
  }
  EXPECT_GT(max_shift, 0.5);
  EXPECT_GT(compared, 20);
}

TEST(Simulator, RejectsBadParameters) {
  TempDir dir("bad");
  SimParams p = test::small_params(Illumination::kDay, 0.1);
  p.rgb_fps = 0;
  auto r = simulate(p, dir.path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("--rgb-fps"), std::string::npos) << r.error().message;
  p = test::small_params(Illumination::kDay, 0.1);
  p.model = geometry::TransformModel::kAffine;
  p.transform = Mat3(2, 0, 0, 0, 2, 0, 1e-3, 0, 1);
  r = simulate(p, dir.path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("--transform: an affine transform needs the last row 0 0 1"),
            std::string::npos)
      << r.error().message;
  p = test::small_params(Illumination::kDay, 0.1);
  p.event_size = {4000, 480};
  p.scene.parked_vehicles = 20;
  r = simulate(p, dir.path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("--event-size"), std::string::npos);
  EXPECT_NE(r.error().message.find("--parked"), std::string::npos);
}

TEST(Simulator, CalibrationFileHoldsTheTransformUsed) {
  TempDir dir("calib");
  SimParams p = test::small_params(Illumination::kDay, 0.1);
  p.rgb_size = {320, 200};
  p.transform = Mat3(0.45, 0.01, 12.5, -0.01, 0.45, -3.25, 0, 0, 1);
  p.model = geometry::TransformModel::kAffine;
  ASSERT_TRUE(simulate(p, dir.path).ok());
  std::ifstream in(dir.path / "calibration_gt.yaml");
  std::string line, transform, model;
  while (std::getline(in, line)) {
    if (line.rfind("transform: ", 0) == 0) transform = line;
    if (line.rfind("transform_model: ", 0) == 0) model = line;
  }
  EXPECT_EQ(transform, "transform: [0.45, 0.01, 12.5, -0.01, 0.45, -3.25, 0, 0, 1]");
  EXPECT_EQ(model, "transform_model: affine");
}

}  // namespace
}  // namespace evfuse::sim
