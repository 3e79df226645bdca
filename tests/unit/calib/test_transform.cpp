#include <random>

#include <gtest/gtest.h>

#include "evfuse/calib/icp.hpp"
#include "evfuse/calib/transform.hpp"

namespace evfuse::calib {
namespace {

const Mat3 kHomography(2.52, -0.043, 203.7, 0.042, 2.50, -23.1, 2.0e-5, -1.2e-5, 1.0);
const Mat3 kAffine(2.48, -0.03, 180.0, 0.035, 2.51, -10.0, 0, 0, 1);

std::vector<PointPair> pairs_with_outliers(const Mat3& t, int n, int outliers, double noise,
                                           std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0, 639), uy(0, 479), big(0, 1900);
  std::normal_distribution<double> g(0, noise);
  std::vector<PointPair> out;
  for (int i = 0; i < n; ++i) {
    const cv::Point2d e(ux(rng), uy(rng));
    out.push_back({e, geometry::apply(t, e) + cv::Point2d(g(rng), g(rng))});
  }
  for (int i = 0; i < outliers; ++i) out.push_back({{ux(rng), uy(rng)}, {big(rng), big(rng)}});
  return out;
}

TEST(Transform, ExactFitsRecoverTheModel) {
  for (const auto& [model, t] : {std::pair{geometry::TransformModel::kAffine, kAffine},
                                 std::pair{geometry::TransformModel::kHomography, kHomography}}) {
    const auto pairs = pairs_with_outliers(t, 50, 0, 0.0, 1);
    const auto fit = fit_transform(model, pairs);
    ASSERT_TRUE(fit.has_value());
    EXPECT_LT(compare_transforms(*fit, t, {640, 480}).max_px, 1e-6);
  }
  // Collinear points do not determine an affine transform.
  std::vector<PointPair> line;
  line.reserve(10);
  for (int i = 0; i < 10; ++i) line.push_back({{i * 1.0, i * 2.0}, {i * 3.0, i * 1.0}});
  EXPECT_FALSE(fit_transform(geometry::TransformModel::kAffine, line).has_value());
}

TEST(Transform, RansacRejectsOutliers) {
  const Ransac ransac({});
  for (const auto& [model, t] : {std::pair{geometry::TransformModel::kAffine, kAffine},
                                 std::pair{geometry::TransformModel::kHomography, kHomography}}) {
    const auto pairs = pairs_with_outliers(t, 300, 300, 0.5, 2);
    const auto r = ransac.process(model, pairs);
    ASSERT_TRUE(r.ok);
    EXPECT_GE(r.inlier_count, 295);
    EXPECT_LE(r.inlier_count, 330);  // a few outliers fall within 8 px by chance
    EXPECT_LT(compare_transforms(r.transform, t, {640, 480}).mean_px, 0.3);
  }
  EXPECT_FALSE(
      ransac.process(geometry::TransformModel::kAffine, pairs_with_outliers(kAffine, 5, 0, 0, 3))
          .ok);
}

TEST(Transform, CompareTransformsKnownShift) {
  const Mat3 shifted = Mat3(1, 0, 3, 0, 1, 4, 0, 0, 1) * kAffine;
  const auto d = compare_transforms(shifted, kAffine, {640, 480});
  EXPECT_NEAR(d.mean_px, 5.0, 1e-9);
  EXPECT_NEAR(d.max_px, 5.0, 1e-9);
  EXPECT_EQ(d.points, 32 * 32);
}

TEST(Icp, ConvergesFromAnOffsetWithClutter) {
  // Edge points on rectangle outlines; RGB = exact image plus clutter points.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<EdgeFrame> frames(4);
  for (int f = 0; f < 4; ++f) {
    for (int k = 0; k < 6; ++k) {
      const double x0 = 40 + 90 * k + 10 * f, y0 = 60 + 55 * ((k + f) % 6), w = 40, h = 25;
      for (int s = 0; s < 40; ++s) {
        const double a = s / 40.0;
        const cv::Point2d pts[4] = {
            {x0 + a * w, y0}, {x0 + a * w, y0 + h}, {x0, y0 + a * h}, {x0 + w, y0 + a * h}};
        for (const auto& p : pts) {
          frames[f].event.emplace_back(p);
          frames[f].rgb.emplace_back(geometry::apply(kHomography, p));
        }
      }
    }
    for (int i = 0; i < 100; ++i) frames[f].rgb.emplace_back(1900 * u(rng), 1190 * u(rng));
  }
  const Mat3 start = Mat3(1, 0, 9, 0, 1, -7, 0, 0, 1) * kHomography;
  Icp::Params p;
  p.min_distance_px = 2;
  const auto r = Icp(p).process(geometry::TransformModel::kHomography, frames, start);
  ASSERT_TRUE(r.ok);
  EXPECT_LT(compare_transforms(r.transform, kHomography, {640, 480}).mean_px, 0.05);
  EXPECT_LT(r.mean_error_px, 0.05);
}

}  // namespace
}  // namespace evfuse::calib
