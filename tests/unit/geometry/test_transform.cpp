// The event -> RGB transform: model names, application, parsing, the inverse and the checks.

#include "evfuse/geometry/transform.hpp"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

namespace evfuse::geometry {
namespace {

const cv::Size kEvent(640, 480);
const cv::Matx33d kAffine(2.5, 0.1, 100, -0.05, 2.4, -20, 0, 0, 1);
const cv::Matx33d kHomography(2.2, 0.1, 15, -0.05, 2.4, 8, 4e-4, 2e-4, 1);

bool has(const Status& st, const std::string& text) {
  return !st.ok() && st.error().message.find(text) != std::string::npos;
}

TEST(TransformModel, ParsesAndPrintsBothNames) {
  EXPECT_EQ(parse_transform_model("affine"), TransformModel::kAffine);
  EXPECT_EQ(parse_transform_model("homography"), TransformModel::kHomography);
  EXPECT_FALSE(parse_transform_model("Affine").has_value());
  EXPECT_FALSE(parse_transform_model("").has_value());
  EXPECT_EQ(to_string(TransformModel::kAffine), "affine");
  EXPECT_EQ(to_string(TransformModel::kHomography), "homography");
}

TEST(Transform, ParsesNineNumbersRowMajor) {
  const auto t = parse_matrix("2.5, 0, 100  0 2.5 -20;0,0,1");
  ASSERT_TRUE(t.ok()) << t.error().message;
  EXPECT_DOUBLE_EQ((*t)(0, 0), 2.5);
  EXPECT_DOUBLE_EQ((*t)(0, 2), 100);
  EXPECT_DOUBLE_EQ((*t)(1, 2), -20);
  EXPECT_DOUBLE_EQ((*t)(2, 2), 1);
  EXPECT_NE(parse_matrix("1 2 3").error().message.find("expected 9 numbers"), std::string::npos);
  EXPECT_NE(parse_matrix("1 2 3 4 5 6 7 8 x").error().message.find("'x' is not a number"),
            std::string::npos);
  EXPECT_TRUE(parse_matrix("[1, 0, 0, 0, 1, 0, 0, 0, 1]").ok());
}

TEST(Transform, ChecksModelInvertibilityAndHorizon) {
  const cv::Size ev(640, 480);
  EXPECT_TRUE(
      check_transform(cv::Matx33d(2, 0, 1, 0, 2, 1, 0, 0, 1), TransformModel::kAffine, ev).ok());
  EXPECT_FALSE(
      check_transform(cv::Matx33d(2, 0, 1, 0, 2, 1, 1e-4, 0, 1), TransformModel::kAffine, ev).ok());
  EXPECT_TRUE(
      check_transform(cv::Matx33d(2, 0, 1, 0, 2, 1, 1e-4, 0, 1), TransformModel::kHomography, ev)
          .ok());
  EXPECT_FALSE(
      check_transform(cv::Matx33d(1, 2, 0, 2, 4, 0, 0, 0, 1), TransformModel::kHomography, ev)
          .ok());  // singular
  EXPECT_FALSE(
      check_transform(cv::Matx33d(1, 0, 0, 0, 1, 0, -0.01, 0, 1), TransformModel::kHomography, ev)
          .ok());
}

TEST(EventToRgb, DefaultIsTheIdentityHomography) {
  const EventToRgb t;
  EXPECT_EQ(t.model(), TransformModel::kHomography);
  EXPECT_EQ(t.matrix(), cv::Matx33d::eye());
  EXPECT_EQ(t.apply(cv::Point2d(12.5, -3)), cv::Point2d(12.5, -3));
  EXPECT_TRUE(t.validate(kEvent).ok());
}

TEST(EventToRgb, AppliesWithTheHomogeneousDivision) {
  const EventToRgb a(TransformModel::kAffine, kAffine);
  const cv::Point2d p = a.apply({10, 20});
  EXPECT_DOUBLE_EQ(p.x, 2.5 * 10 + 0.1 * 20 + 100);
  EXPECT_DOUBLE_EQ(p.y, -0.05 * 10 + 2.4 * 20 - 20);
  // Scaling a homography's matrix does not change the map.
  const EventToRgb h(TransformModel::kHomography, kHomography);
  const EventToRgb h3(TransformModel::kHomography, kHomography * 3.0);
  const cv::Point2d q = h.apply({30, 40});
  const double w = 4e-4 * 30 + 2e-4 * 40 + 1;
  EXPECT_NEAR(q.x, (2.2 * 30 + 0.1 * 40 + 15) / w, 1e-12);
  EXPECT_NEAR(q.y, (-0.05 * 30 + 2.4 * 40 + 8) / w, 1e-12);
  EXPECT_NEAR(cv::norm(h3.apply(cv::Point2d(30, 40)) - q), 0, 1e-12);
  // The vector overload and the free function agree with the point overload.
  const std::vector<cv::Point2d> pts{{0, 0}, {639, 0}, {0, 479}, {639, 479}, {30, 40}};
  const auto mapped = h.apply(pts);
  ASSERT_EQ(mapped.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(mapped[i], h.apply(pts[i]));
    EXPECT_EQ(mapped[i], apply(kHomography, pts[i]));
  }
  EXPECT_EQ(mapped[0], cv::Point2d(15, 8));
}

TEST(EventToRgb, InverseMapsPointsBack) {
  for (const EventToRgb& t : {EventToRgb(TransformModel::kAffine, kAffine),
                              EventToRgb(TransformModel::kHomography, kHomography)}) {
    const EventToRgb inv = t.inverse();
    EXPECT_EQ(inv.model(), t.model());
    const cv::Matx33d id = t.matrix() * inv.matrix();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(id(r, c), r == c ? 1.0 : 0.0, 1e-9) << r << c;
    }
    for (double y = 0; y < kEvent.height; y += 47.9) {
      for (double x = 0; x < kEvent.width; x += 63.9) {
        const cv::Point2d back = inv.apply(t.apply({x, y}));
        EXPECT_NEAR(back.x, x, 1e-9);
        EXPECT_NEAR(back.y, y, 1e-9);
      }
    }
  }
  // An affine inverse keeps the exact last row, so it is a valid affine transform itself.
  const EventToRgb inv = EventToRgb(TransformModel::kAffine, kAffine).inverse();
  EXPECT_EQ(inv.matrix()(2, 0), 0.0);
  EXPECT_EQ(inv.matrix()(2, 1), 0.0);
  EXPECT_EQ(inv.matrix()(2, 2), 1.0);
  EXPECT_TRUE(inv.validate({1920, 1200}).ok());
}

TEST(EventToRgb, ValidTransformsPass) {
  EXPECT_TRUE(EventToRgb(TransformModel::kAffine, kAffine).validate(kEvent).ok());
  EXPECT_TRUE(EventToRgb(TransformModel::kHomography, kHomography).validate(kEvent).ok());
  EXPECT_TRUE(EventToRgb(TransformModel::kHomography, kAffine).validate(kEvent).ok());
  // A negative overall scale is the same projective map.
  EXPECT_TRUE(EventToRgb(TransformModel::kHomography, kHomography * -1.0).validate(kEvent).ok());
}

TEST(EventToRgb, InvalidMatricesAreRejectedWithAMessage) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  cv::Matx33d m = kHomography;
  m(1, 1) = nan;
  EXPECT_TRUE(has(EventToRgb(TransformModel::kHomography, m).validate(kEvent), "finite"));
  m(1, 1) = inf;
  EXPECT_TRUE(has(EventToRgb(TransformModel::kHomography, m).validate(kEvent), "finite"));
  EXPECT_TRUE(has(check_invertible(m), "finite"));
  // Singular: the second row is twice the first.
  const cv::Matx33d singular(1, 2, 3, 2, 4, 6, 0, 0, 1);
  EXPECT_TRUE(
      has(EventToRgb(TransformModel::kAffine, singular).validate(kEvent), "not invertible"));
  EXPECT_TRUE(has(check_invertible(cv::Matx33d::zeros()), "not invertible"));
  EXPECT_TRUE(check_invertible(kHomography).ok());
  // Affine with a projective last row, or with a last row scaled away from 1.
  EXPECT_TRUE(
      has(EventToRgb(TransformModel::kAffine, kHomography).validate(kEvent), "last row 0 0 1"));
  EXPECT_TRUE(
      has(EventToRgb(TransformModel::kAffine, kAffine * 2.0).validate(kEvent), "last row 0 0 1"));
  // The denominator 1 - x / 320 changes sign inside the 640-pixel-wide event image.
  const cv::Matx33d horizon(1, 0, 0, 0, 1, 0, -1.0 / 320, 0, 1);
  EXPECT_TRUE(has(EventToRgb(TransformModel::kHomography, horizon).validate(kEvent), "horizon"));
  // ... but not inside a 300-pixel-wide one.
  EXPECT_TRUE(EventToRgb(TransformModel::kHomography, horizon).validate({300, 200}).ok());
  // Zero on a corner (x = 512 of a 513-pixel-wide image) counts as crossing.
  const cv::Matx33d edge(1, 0, 0, 0, 1, 0, -1.0 / 512, 0, 1);
  EXPECT_TRUE(has(EventToRgb(TransformModel::kHomography, edge).validate({513, 100}), "horizon"));
  EXPECT_TRUE(EventToRgb(TransformModel::kHomography, edge).validate({512, 100}).ok());
}

TEST(EventToRgb, EqualityComparesModelAndMatrix) {
  const EventToRgb a(TransformModel::kHomography, kHomography);
  EXPECT_EQ(a, EventToRgb(TransformModel::kHomography, kHomography));
  EXPECT_FALSE(a == EventToRgb(TransformModel::kAffine, kHomography));
  cv::Matx33d m = kHomography;
  m(0, 2) = std::nextafter(m(0, 2), 100.0);
  EXPECT_FALSE(a == EventToRgb(TransformModel::kHomography, m));
}

}  // namespace
}  // namespace evfuse::geometry
