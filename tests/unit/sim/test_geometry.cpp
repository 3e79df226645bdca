// Geometry of the rig and the anti-aliased rasteriser: the default transform's shape and
// sub-pixel edge positions (transform parsing and checks: tests/unit/geometry).

#include <gtest/gtest.h>

#include <cmath>

#include "evfuse/sim/geometry.hpp"
#include "evfuse/sim/raster.hpp"

namespace evfuse::sim {
namespace {

TEST(Transform, DefaultIsCloseToThePapersRig) {
  const cv::Size ev(640, 480), rgb(1920, 1200);
  const Mat3 t = default_event_to_rgb(ev, rgb, geometry::TransformModel::kHomography, 1.0);
  EXPECT_TRUE(geometry::check_transform(t, geometry::TransformModel::kHomography, ev).ok());
  // Scale about 2.5: one event pixel near the centre spans about 2.5 RGB pixels.
  const cv::Point2d a = geometry::apply(t, {319.5, 239.5});
  const cv::Point2d b = geometry::apply(t, {320.5, 239.5});
  EXPECT_NEAR(std::hypot(b.x - a.x, b.y - a.y), 2.5, 0.05);
  // The event centre lands 2 % right and 1 % above the RGB centre.
  EXPECT_NEAR(a.x, 959.5 + 38.4, 1.0);
  EXPECT_NEAR(a.y, 599.5 - 12.0, 1.0);
  const Mat3 affine = default_event_to_rgb(ev, rgb, geometry::TransformModel::kAffine, 1.0);
  EXPECT_TRUE(geometry::check_transform(affine, geometry::TransformModel::kAffine, ev).ok());
  // Scaling the RGB image scales the transform's output.
  const Mat3 half =
      default_event_to_rgb(ev, {960, 600}, geometry::TransformModel::kHomography, 1.0);
  const cv::Point2d h = geometry::apply(half, {100, 50});
  const cv::Point2d f = geometry::apply(t, {100, 50});
  EXPECT_NEAR(h.x, (f.x - 959.5) / 2 + 479.5, 1e-9);
  EXPECT_NEAR(h.y, (f.y - 599.5) / 2 + 299.5, 1e-9);
}

TEST(Raster, EdgesKeepSubPixelPositions) {
  // A long horizontal bar from x = 10.3 to 50.8: along every row the coverage-weighted centre
  // is the true centre and the summed coverage the true width.
  const std::vector<cv::Point2d> bar{{10.3, 4.25}, {50.8, 4.25}, {50.8, 12.6}, {10.3, 12.6}};
  cv::Mat img(20, 64, CV_32FC1, cv::Scalar(0));
  rasterize(bar, img.size(), [&](int x, int y, float a) { img.at<float>(y, x) = a; });
  double sum = 0, moment = 0;
  for (int x = 0; x < img.cols; ++x) {
    sum += img.at<float>(8, x);
    moment += static_cast<double>(x) * img.at<float>(8, x);
  }
  EXPECT_NEAR(sum, 40.5, 1e-5);
  EXPECT_NEAR(moment / sum, (10.3 + 50.8) / 2, 1e-3);  // pixel-centre moments: 6e-4 off
  double col = 0;
  for (int y = 0; y < img.rows; ++y) col += img.at<float>(y, 30);
  EXPECT_NEAR(col, 12.6 - 4.25, 1e-5);
  EXPECT_FLOAT_EQ(img.at<float>(8, 10), 0.2f);  // 10.3 - 0.5 .. 10.5 covered: 0.2
  EXPECT_FLOAT_EQ(img.at<float>(8, 11), 1.0f);
  EXPECT_FLOAT_EQ(img.at<float>(8, 9), 0.0f);
}

TEST(Raster, RotatedSquareHasItsAreaAndClipsToTheImage) {
  std::vector<cv::Point2d> sq;
  const double c = std::cos(0.4), s = std::sin(0.4);
  for (const auto& p : std::vector<cv::Point2d>{{-8, -8}, {8, -8}, {8, 8}, {-8, 8}})
    sq.push_back({30.37 + c * p.x - s * p.y, 20.61 + s * p.x + c * p.y});
  double sum = 0, mx = 0, my = 0;
  rasterize(sq, {64, 48}, [&](int x, int y, float a) {
    sum += a;
    mx += static_cast<double>(x) * a;
    my += static_cast<double>(y) * a;
  });
  EXPECT_NEAR(sum, 256, 256 * 0.01);  // corners are approximated
  EXPECT_NEAR(mx / sum, 30.37, 0.01);
  EXPECT_NEAR(my / sum, 20.61, 0.01);
  EXPECT_NEAR(polygon_area(sq), 256, 1e-9);
  int calls = 0;
  rasterize(sq, {25, 48}, [&](int x, int, float) {
    EXPECT_LT(x, 25);
    ++calls;
  });
  EXPECT_GT(calls, 0);
}

}  // namespace
}  // namespace evfuse::sim
