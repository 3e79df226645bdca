// Pixel-exact checks of the two- and three-frame differences on small hand-made images.

#include <gtest/gtest.h>

#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "evfuse/vision/motion.hpp"

namespace {

using evfuse::vision::DifferenceParams;
using evfuse::vision::ThreeFrameMotion;
using evfuse::vision::TwoFrameMotion;

cv::Mat gray(std::initializer_list<std::uint8_t> v, int rows, int cols) {
  EXPECT_EQ(static_cast<int>(v.size()), rows * cols);
  return cv::Mat(std::vector<std::uint8_t>(v), true).reshape(1, rows).clone();
}

bool equal(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a != b) == 0;
}

TEST(VisionTwoFrame, ThresholdIsStrictAndPixelExact) {
  DifferenceParams p;
  p.threshold = 10;
  TwoFrameMotion m(p);
  const cv::Mat a = gray({0, 10, 20, 30, 100, 200, 255, 0}, 2, 4);
  const cv::Mat b = gray({10, 0, 31, 19, 111, 189, 244, 11}, 2, 4);
  // |a-b| = 10, 10, 11, 11, 11, 11, 11, 11: exactly T is not motion, T+1 is.
  const cv::Mat expected = gray({0, 0, 255, 255, 255, 255, 255, 255}, 2, 4);
  cv::Mat mask;
  EXPECT_FALSE(m.process(a, mask));
  EXPECT_EQ(cv::countNonZero(mask), 0);
  ASSERT_EQ(mask.size(), a.size());
  EXPECT_TRUE(m.process(b, mask));
  EXPECT_TRUE(equal(mask, expected)) << mask;
  cv::Mat direct;
  m.difference(a, b, direct);
  EXPECT_TRUE(equal(direct, expected));
}

TEST(VisionTwoFrame, BgrInputUsesOpenCvGreyConversion) {
  DifferenceParams p;
  p.threshold = 5;
  TwoFrameMotion m(p);
  cv::Mat a(3, 3, CV_8UC3, cv::Scalar(10, 20, 30));
  cv::Mat b = a.clone();
  b.at<cv::Vec3b>(1, 1) = cv::Vec3b(10, 20, 90);  // red +60: grey +~18
  b.at<cv::Vec3b>(0, 0) = cv::Vec3b(30, 20, 30);  // blue +20: grey +~2 (below T)
  cv::Mat mask;
  m.process(a, mask);
  ASSERT_TRUE(m.process(b, mask));
  cv::Mat expected = cv::Mat::zeros(3, 3, CV_8UC1);
  expected.at<std::uint8_t>(1, 1) = 255;
  EXPECT_TRUE(equal(mask, expected)) << mask;
}

TEST(VisionTwoFrame, OpeningRemovesIsolatedPixels) {
  DifferenceParams p;
  p.threshold = 10;
  p.open_kernel = 3;
  TwoFrameMotion m(p);
  cv::Mat a = cv::Mat::zeros(12, 12, CV_8UC1);
  cv::Mat b = a.clone();
  b.at<std::uint8_t>(1, 1) = 200;      // a speck
  b(cv::Rect(5, 5, 5, 5)).setTo(200);  // a blob
  cv::Mat mask;
  m.process(a, mask);
  ASSERT_TRUE(m.process(b, mask));
  EXPECT_EQ(mask.at<std::uint8_t>(1, 1), 0);
  EXPECT_EQ(mask.at<std::uint8_t>(7, 7), 255);
  // Opening with a 3x3 ellipse (a cross) keeps the 5x5 square except its four corners.
  EXPECT_EQ(cv::countNonZero(mask), 25 - 4);
}

TEST(VisionTwoFrame, ResetForgetsThePreviousFrame) {
  TwoFrameMotion m(DifferenceParams{});
  const cv::Mat a = cv::Mat::zeros(4, 4, CV_8UC1);
  const cv::Mat b = cv::Mat(4, 4, CV_8UC1, cv::Scalar(255));
  cv::Mat mask;
  m.process(a, mask);
  m.reset();
  EXPECT_FALSE(m.process(b, mask));
  EXPECT_EQ(cv::countNonZero(mask), 0);
}

TEST(VisionTwoFrame, InvalidParamsAreRejected) {
  DifferenceParams p;
  p.threshold = 300;
  p.open_kernel = 4;
  const auto issues = p.validate("two_frame");
  ASSERT_EQ(issues.size(), 2U);
  EXPECT_EQ(issues[0].key, "two_frame.threshold");
  EXPECT_EQ(issues[1].key, "two_frame.open_kernel");
  EXPECT_THROW(TwoFrameMotion{p}, std::invalid_argument);
}

TEST(VisionThreeFrame, AndOfBothIntervalsPixelExact) {
  DifferenceParams p;
  p.threshold = 10;
  ThreeFrameMotion m(p);
  // Pixel 0 changes in both intervals, pixel 1 only in the first, pixel 2 only in the second,
  // pixel 3 never; pixel 4 changes by exactly T in the second interval (not motion).
  const cv::Mat f0 = gray({0, 0, 50, 50, 100, 0}, 1, 6);
  const cv::Mat f1 = gray({50, 50, 50, 50, 150, 0}, 1, 6);
  const cv::Mat f2 = gray({0, 50, 0, 55, 160, 0}, 1, 6);
  const cv::Mat expected = gray({255, 0, 0, 0, 0, 0}, 1, 6);
  cv::Mat mask;
  EXPECT_FALSE(m.process(f0, mask));
  EXPECT_FALSE(m.process(f1, mask));
  EXPECT_EQ(cv::countNonZero(mask), 0);
  EXPECT_TRUE(m.process(f2, mask));
  EXPECT_TRUE(equal(mask, expected)) << mask;
  cv::Mat direct;
  m.difference(f0, f1, f2, direct);
  EXPECT_TRUE(equal(direct, expected));
}

TEST(VisionThreeFrame, MovingSquareLeavesNoGhost) {
  // A bright 4x4 square moves 4 px right per frame. The two-frame mask at t covers the old and
  // the new position; the three-frame mask keeps only pixels that changed in both intervals.
  auto frame = [](int x) {
    cv::Mat f = cv::Mat::zeros(8, 20, CV_8UC1);
    f(cv::Rect(x, 2, 4, 4)).setTo(200);
    return f;
  };
  DifferenceParams p;
  p.threshold = 20;
  ThreeFrameMotion three(p);
  TwoFrameMotion two(p);
  cv::Mat m3;
  cv::Mat m2;
  for (int x : {0, 4, 8}) {
    three.process(frame(x), m3);
    two.process(frame(x), m2);
  }
  // Two-frame (4 -> 8): columns 4..11 set; three-frame: |f8-f4| AND |f4-f0|: only the square
  // at x = 4..7 changed in both intervals.
  cv::Mat e2 = cv::Mat::zeros(8, 20, CV_8UC1);
  e2(cv::Rect(4, 2, 8, 4)).setTo(255);
  cv::Mat e3 = cv::Mat::zeros(8, 20, CV_8UC1);
  e3(cv::Rect(4, 2, 4, 4)).setTo(255);
  EXPECT_TRUE(equal(m2, e2)) << m2;
  EXPECT_TRUE(equal(m3, e3)) << m3;
}

TEST(VisionMotionPipeline, MatchesStandaloneDifferencesWithoutStabilisation) {
  cv::RNG rng(7);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 5; ++i) {
    cv::Mat f(30, 40, CV_8UC1);
    rng.fill(f, cv::RNG::UNIFORM, 0, 256);
    frames.push_back(f);
  }
  for (auto kind : {evfuse::vision::MotionPipeline::Difference::kTwoFrame,
                    evfuse::vision::MotionPipeline::Difference::kThreeFrame}) {
    evfuse::vision::MotionPipeline::Params pp;
    pp.difference = kind;
    pp.stabilise = false;
    pp.mask.threshold = 40;
    evfuse::vision::MotionPipeline pipe(pp);
    TwoFrameMotion two(pp.mask);
    ThreeFrameMotion three(pp.mask);
    for (const cv::Mat& f : frames) {
      const auto& r = pipe.process(f);
      cv::Mat expected;
      const bool ready = kind == evfuse::vision::MotionPipeline::Difference::kTwoFrame
                             ? two.process(f, expected)
                             : three.process(f, expected);
      EXPECT_EQ(r.ready, ready);
      EXPECT_TRUE(equal(r.mask, expected));
      EXPECT_NEAR(r.diagnostics.moving_fraction,
                  static_cast<double>(cv::countNonZero(expected)) / 1200.0, 1e-12);
    }
  }
}

}  // namespace
