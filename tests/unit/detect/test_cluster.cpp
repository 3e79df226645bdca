#include <chrono>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "evfuse/detect/backend.hpp"

namespace evfuse::detect {
namespace {

/// @brief A 960 x 600 polarity frame (127 = no event) with blobs and salt noise.
struct Frame {
  cv::Mat image{600, 960, CV_8UC1, cv::Scalar(127)};
  std::vector<cv::Rect> blobs;
  std::mt19937 rng{7};

  /// @brief A blob: a 1 px ON outline (its exact extent) around random OFF / ON events, every
  /// pixel active, so a blob of w x h px has (w / 2) x (h / 2) active cells.
  void blob(const cv::Rect& r) {
    blobs.push_back(r);
    std::bernoulli_distribution on(0.5);
    for (int y = r.y + 1; y < r.y + r.height - 1; ++y) {
      for (int x = r.x + 1; x < r.x + r.width - 1; ++x) image.at<uchar>(y, x) = on(rng) ? 255 : 0;
    }
    cv::rectangle(image, r, cv::Scalar(255), 1);
  }
  /// @brief Single-pixel events at least 20 px from every blob.
  void salt(int count) {
    std::uniform_int_distribution<int> ux(0, image.cols - 1);
    std::uniform_int_distribution<int> uy(0, image.rows - 1);
    for (int placed = 0; placed < count;) {
      const cv::Point p(ux(rng), uy(rng));
      bool near = false;
      for (const auto& b : blobs) {
        near = near || cv::Rect(b.x - 20, b.y - 20, b.width + 40, b.height + 40).contains(p);
      }
      if (near) continue;
      image.at<uchar>(p) = placed % 2 == 0 ? 0 : 255;
      ++placed;
    }
  }
};

Frame scene() {
  Frame f;
  f.blob({100, 100, 40, 30});  // 20 x 15 = 300 cells of 2 x 2 px
  f.blob({400, 300, 60, 50});  // 750 cells
  f.blob({800, 500, 8, 10});   // 4 x 5 = 20 cells: score 20 / 48
  f.blob({600, 50, 20, 6});    // 30 cells but 6 px high < min_size 8: dropped
  f.blob({700, 200, 4, 4});    // 4 cells < min_points 12: dropped
  f.salt(300);
  return f;
}

std::unique_ptr<Backend> make(const ClusterParams& p) {
  auto b = make_cluster_backend(p);
  EXPECT_TRUE(b) << b.error().message;
  return std::move(b.value());
}

void expect_box(const Detection& d, const cv::Rect& r, float score) {
  EXPECT_EQ(d.box, (Box{static_cast<float>(r.x), static_cast<float>(r.y),
                        static_cast<float>(r.width), static_cast<float>(r.height)}));
  EXPECT_FLOAT_EQ(d.score, score);
  EXPECT_EQ(d.class_id, 2u);  // CAR
}

TEST(ClusterBackend, ThreeBlobsWithTheirExtents) {
  const Frame f = scene();
  auto backend = make(ClusterParams{});
  const auto d = backend->detect(f.image);
  ASSERT_EQ(d.size(), 3u);
  expect_box(d[0], f.blobs[0], 1.0f);
  expect_box(d[1], f.blobs[1], 1.0f);
  expect_box(d[2], f.blobs[2], 20.0f / 48.0f);
  EXPECT_EQ(backend->classes().name(static_cast<int>(d[0].class_id)), "CAR");
  EXPECT_EQ(backend->describe(),
            "cluster eps=6 min_samples=4 min_points=12 downsample=2 threshold=1 class=CAR");
  EXPECT_GT(backend->times().preprocess.count(), 0.0);
  // The same frame as BGR gives the same boxes.
  cv::Mat bgr;
  cv::cvtColor(f.image, bgr, cv::COLOR_GRAY2BGR);
  EXPECT_EQ(backend->detect(bgr), d);
  // Timing on this machine (reported, not asserted).
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 20; ++i) (void)backend->detect(f.image);
  const std::chrono::duration<double, std::milli> ms = std::chrono::steady_clock::now() - t0;
  std::printf("cluster detect 960x600: %.2f ms per frame\n", ms.count() / 20);
}

TEST(ClusterBackend, MinPointsAndMinSizeFilter) {
  const Frame f = scene();
  ClusterParams p;
  p.min_points = 4;
  p.min_size = {0, 0};
  auto d = make(p)->detect(f.image);
  ASSERT_EQ(d.size(), 5u);
  // Scores min(1, cells / 16): 1 for four blobs, ties in scan order (the 20 x 6 px blob at y 50
  // first), and 4 / 16 for the 4 x 4 px blob.
  expect_box(d[0], f.blobs[3], 1.0f);
  expect_box(d[1], f.blobs[0], 1.0f);
  expect_box(d[2], f.blobs[1], 1.0f);
  expect_box(d[3], f.blobs[2], 1.0f);
  expect_box(d[4], f.blobs[4], 0.25f);
  p.min_size = {8, 8};
  d = make(p)->detect(f.image);
  ASSERT_EQ(d.size(), 3u);  // 20 x 6 and 4 x 4 px are below 8 x 8
  p.min_size = {0, 0};
  p.min_points = 301;
  d = make(p)->detect(f.image);
  ASSERT_EQ(d.size(), 1u);
  expect_box(d[0], f.blobs[1], 750.0f / (4 * 301));
}

TEST(ClusterBackend, ThresholdAndDownsample) {
  cv::Mat img(40, 40, CV_8UC1, cv::Scalar(127));
  img(cv::Rect(5, 7, 9, 11)).setTo(130);  // odd extents: cells of 1 px are exact
  ClusterParams p;
  p.downsample = 1;
  p.min_points = 10;
  p.min_size = {1, 1};
  p.threshold = 3;
  auto d = make(p)->detect(img);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].box, (Box{5, 7, 9, 11}));
  p.threshold = 4;  // |130 - 127| = 3 < 4: nothing is active
  EXPECT_TRUE(make(p)->detect(img).empty());
  p.threshold = 3;
  p.downsample = 4;  // cells 4..16 x 4..20: the box grows to the cells' extents
  p.min_points = 1;
  d = make(p)->detect(img);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].box, (Box{4, 4, 12, 16}));
  EXPECT_TRUE(make(p)->detect(cv::Mat()).empty());
}

TEST(ClusterBackend, InvalidParamsAreErrors) {
  ClusterParams p;
  p.class_name = "TRAM";
  auto b = make_cluster_backend(p);
  ASSERT_FALSE(b);
  EXPECT_EQ(b.error().message,
            "cluster detector: cluster.class_name: 'TRAM' is not in the class map {PEDESTRIAN, "
            "BICYCLE, CAR, MOTORCYCLE, BUS, TRUCK, EMERGENCY_VEHICLE}");
  p = {};
  p.eps = 0;
  EXPECT_FALSE(make_cluster_backend(p));
  p = {};
  p.downsample = 0;
  EXPECT_EQ(p.validate("x").front().key, "x.downsample");
  p = {};
  p.min_size = {-1, 2};
  EXPECT_EQ(p.validate("x").front().key, "x.min_size");
}

}  // namespace
}  // namespace evfuse::detect
