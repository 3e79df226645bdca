// The ground truth's geometry, measured on the simulator's own output files:
// (1) events of a 5 ms window centred on an RGB frame time, warped with the ground-truth
//     transform, lie on the moving edges of that RGB frame within 1 px (mean distance to the
//     Canny edges inside moving-object boxes), and a transform perturbed by 3 px does not;
// (2) the L-EB boxes hold where the events are.
//
// Why a 5 ms window centred on the frame time: the RGB exposure is centred on t_us too, so the
// events of [t - 2.5 ms, t + 2.5 ms) describe the same scene state on average; the fastest
// traffic (1300 cm/s, 0.21 RGB px/ms at 960x600) moves +-0.5 px within it, mean 0.26 px. A
// window that ends at t (the paper's accumulation) would lag the RGB edges by half a window.

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "sim_test_util.hpp"

namespace evfuse::sim {
namespace {

using test::TempDir;

struct Recording {
  std::unique_ptr<TempDir> dir;
  SimSummary summary;
  test::Decoded decoded;
  io::LabelFile rgb, eb;
};

Recording record(const SimParams& p, const std::string& tag) {
  Recording r;
  r.dir = std::make_unique<TempDir>(tag);
  auto s = simulate(p, r.dir->path);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  if (!s.ok()) return r;
  r.summary = s.value();
  r.decoded = test::decode(r.dir->path / "events.raw");
  r.rgb = io::read_openlabel(r.dir->path / "labels_rgb.json").value();
  r.eb = io::read_openlabel(r.dir->path / "labels_eb.json").value();
  return r;
}

float bilinear(const cv::Mat& m, cv::Point2d p) {
  const int x = static_cast<int>(std::floor(p.x)), y = static_cast<int>(std::floor(p.y));
  const float fx = static_cast<float>(p.x - x), fy = static_cast<float>(p.y - y);
  const auto v = [&](int xx, int yy) { return m.at<float>(yy, xx); };
  return (1 - fy) * ((1 - fx) * v(x, y) + fx * v(x + 1, y)) +
         fy * ((1 - fx) * v(x, y + 1) + fx * v(x + 1, y + 1));
}

struct EdgeDistance {
  double mean_px = 0;
  std::size_t events = 0;
};

/// Per frame: distance to the RGB moving edges, the moving-object region, the events of moving
/// objects in the window centred on the frame time.
struct EdgeFrame {
  cv::Mat dist, region;
  std::vector<Event> events;
};

std::vector<EdgeFrame> edge_frames(const Recording& r) {
  std::vector<EdgeFrame> out;
  for (std::size_t i = 1; i < r.rgb.frames.size(); ++i) {
    const auto& fr = r.rgb.frames[i];
    const auto& fe = r.eb.frames[i];
    const cv::Mat grey =
        cv::imread((r.dir->path / "rgb" / fr.image_file_name).string(), cv::IMREAD_GRAYSCALE);
    EdgeFrame f;
    f.region = cv::Mat(grey.size(), CV_8UC1, cv::Scalar(0));
    for (const auto& o : fr.objects) {
      if (!o.moving) continue;
      cv::rectangle(
          f.region,
          cv::Rect2d(o.box.x_center - o.box.width / 2 - 4, o.box.y_center - o.box.height / 2 - 4,
                     o.box.width + 8, o.box.height + 8),
          cv::Scalar(255), cv::FILLED);
    }
    cv::Mat edges, blurred;
    cv::GaussianBlur(grey, blurred, {3, 3}, 0);
    cv::Canny(blurred, edges, 15, 45);  // low thresholds: weak edges (roof on body) count too
    edges &= f.region;
    if (cv::countNonZero(edges) == 0) continue;
    cv::distanceTransform(255 - edges, f.dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    for (const auto& e :
         test::window(r.decoded.events, fr.t - Microseconds{2500}, fr.t + Microseconds{2500})) {
      bool on_object = false;
      for (const auto& o : fe.objects) on_object = on_object || test::inside(o.box, e.x, e.y, 1);
      if (on_object) f.events.push_back(e);
    }
    out.push_back(std::move(f));
  }
  return out;
}

/// Mean distance (RGB px) from the warped events of moving objects to the RGB moving edges.
EdgeDistance edge_distance(const std::vector<EdgeFrame>& frames, const Mat3& event_to_rgb) {
  double sum = 0;
  std::size_t n = 0;
  for (const auto& f : frames) {
    for (const auto& e : f.events) {
      const cv::Point2d p =
          geometry::apply(event_to_rgb, {static_cast<double>(e.x), static_cast<double>(e.y)});
      if (p.x < 0 || p.y < 0 || p.x >= f.dist.cols - 1 || p.y >= f.dist.rows - 1) continue;
      if (f.region.at<std::uint8_t>(static_cast<int>(p.y), static_cast<int>(p.x)) == 0) continue;
      sum += bilinear(f.dist, p);
      ++n;
    }
  }
  return {n > 0 ? sum / static_cast<double>(n) : 1e9, n};
}

TEST(GroundTruthGeometry, WarpedEventsLieOnTheRgbMovingEdges) {
  SimParams p = test::small_params(Illumination::kDay, 1.0, 3);
  // Dense traffic in both flows: vertical and horizontal edges both constrain the transform.
  p.scene.moving_objects = 24;
  p.scene.seed = 2;
  const Recording r = record(p, "edges");
  ASSERT_FALSE(r.decoded.events.empty());
  const Mat3 t = r.summary.transform;
  const auto frames = edge_frames(r);
  const EdgeDistance truth = edge_distance(frames, t);
  // The ground truth is the best transform among its 1 px shifts.
  for (double dy = -1; dy <= 1; dy += 1) {
    for (double dx = -1; dx <= 1; dx += 1) {
      if (dx == 0 && dy == 0) continue;
      EXPECT_GT(edge_distance(frames, translation(dx, dy) * t).mean_px, truth.mean_px)
          << "shift " << dx << ", " << dy;
    }
  }
  // Perturbed by 3 px, the same measure fails clearly.
  std::cout << "[ measure  ] edge distance: ground truth " << truth.mean_px << " px over "
            << truth.events << " events; perturbed by 3 px:";
  for (const cv::Point2d d : {cv::Point2d{3, 0}, {-3, 0}, {0, 3}, {0, -3}}) {
    const double m = edge_distance(frames, translation(d.x, d.y) * t).mean_px;
    std::cout << " (" << d.x << ", " << d.y << ") " << m;
    EXPECT_GT(m, 1.2) << "shift " << d.x << ", " << d.y;
  }
  std::cout << " px\n";
  EXPECT_GT(truth.events, 5000u);
  EXPECT_LE(truth.mean_px, 1.0);
}

TEST(GroundTruthGeometry, LebBoxesHoldTheEventsOfMovingObjects) {
  // Without shadows, wind and sensor noise every event comes from a moving object.
  SimParams p = test::small_params(Illumination::kDay, 1.0, 4);
  p.rgb_size = {480, 300};
  p.scene.shadows = false;
  p.scene.wiggle = false;
  p.noise = false;
  const Recording r = record(p, "boxes");
  std::size_t all = 0, in_boxes = 0, boxes = 0, boxes_with_events = 0;
  for (const auto& f : r.eb.frames) {
    const auto ev =
        test::window(r.decoded.events, f.t - Microseconds{2500}, f.t + Microseconds{2500});
    for (const auto& e : ev) {
      bool in = false;
      for (const auto& o : f.objects) in = in || test::inside(o.box, e.x, e.y, 1);
      in_boxes += in;
    }
    all += ev.size();
    for (const auto& o : f.objects) {
      ++boxes;
      bool any = false;
      for (const auto& e : ev) any = any || test::inside(o.box, e.x, e.y);
      boxes_with_events += any || o.occlusion_ratio > 0.5;
    }
  }
  const double fraction = static_cast<double>(in_boxes) / static_cast<double>(all);
  std::cout << "[ measure  ] L-EB boxes: " << fraction * 100 << " % of " << all
            << " events inside, " << boxes_with_events << " / " << boxes
            << " boxes with events (or occluded > 50 %)\n";
  EXPECT_GT(all, 10000u);
  EXPECT_GE(fraction, 0.9);
  EXPECT_EQ(boxes_with_events, boxes);
}

}  // namespace
}  // namespace evfuse::sim
