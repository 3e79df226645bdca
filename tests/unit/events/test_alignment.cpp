#include "evfuse/events/alignment.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "evfuse/events/accumulator.hpp"
#include "synthetic.hpp"

namespace evfuse::events {
namespace {

using testing::ev;

EventAligner::Params affine_params() {
  EventAligner::Params p;
  p.event_size = {64, 48};
  p.rgb_size = cv::Size(220, 160);
  p.transform = cv::Matx33d(3, 0, 10,  //
                            0, 3, 5,   //
                            0, 0, 1);
  return p;
}

TEST(EventAligner, AffineMovesAPixelExactly) {
  const EventAligner aligner(affine_params());
  cv::Mat frame(48, 64, CV_8UC1, cv::Scalar(kPixelNone));
  frame.at<std::uint8_t>(20, 30) = kPixelOn;
  frame.at<std::uint8_t>(21, 30) = kPixelOff;
  cv::Mat out;
  aligner.warp(frame, out);
  ASSERT_EQ(out.size(), cv::Size(220, 160));
  ASSERT_EQ(out.type(), CV_8UC1);
  // (30, 20) -> (100, 65); at 3x scale each event pixel covers the 3x3 RGB block around it.
  for (int v = 0; v < 160; ++v) {
    for (int u = 0; u < 220; ++u) {
      std::uint8_t want = kPixelNone;
      if (u >= 99 && u <= 101 && v >= 64 && v <= 66) want = kPixelOn;
      if (u >= 99 && u <= 101 && v >= 67 && v <= 69) want = kPixelOff;
      ASSERT_EQ(out.at<std::uint8_t>(v, u), want) << u << "," << v;
    }
  }
  const auto q = aligner.map_event(ev(0, 30, 20));
  ASSERT_TRUE(q.has_value());
  EXPECT_EQ(*q, cv::Point2f(100.0F, 65.0F));
  const auto r = aligner.map_point({30.5, 20.25});
  ASSERT_TRUE(r.has_value());
  EXPECT_DOUBLE_EQ(r->x, 101.5);
  EXPECT_DOUBLE_EQ(r->y, 65.75);
  EXPECT_FALSE(aligner.map_event(ev(0, 64, 0)).has_value());
}

TEST(EventAligner, UnmappedAreaIsGrayAndValuesStayExact) {
  EventAligner::Params p = affine_params();
  p.rgb_size = cv::Size(300, 200);  // larger than the warped sensor: right/bottom unmapped
  const EventAligner aligner(p);
  std::vector<Event> evs = testing::random_events(2000, 64, 48, 2, 5);
  cv::Mat frame;
  render_polarity(evs, p.event_size, frame);
  cv::Mat out;
  aligner.warp(frame, out);
  for (int v = 0; v < out.rows; ++v) {
    for (int u = 0; u < out.cols; ++u) {
      const std::uint8_t val = out.at<std::uint8_t>(v, u);
      ASSERT_TRUE(val == 0 || val == 127 || val == 255);
      // Source pixel of (u, v): round((u - 10) / 3), round((v - 5) / 3).
      const int sx = static_cast<int>(std::floor((u - 10) / 3.0 + 0.5));
      const int sy = static_cast<int>(std::floor((v - 5) / 3.0 + 0.5));
      const bool inside = sx >= 0 && sx < 64 && sy >= 0 && sy < 48;
      ASSERT_EQ(val, inside ? frame.at<std::uint8_t>(sy, sx) : 127) << u << "," << v;
    }
  }
  // Explicit fill for float images (time surfaces).
  cv::Mat ts(48, 64, CV_32FC1, cv::Scalar(0.5)), ts_out;
  aligner.warp(ts, ts_out, 0.0);
  EXPECT_EQ(ts_out.at<float>(199, 299), 0.0F);
  EXPECT_EQ(ts_out.at<float>(65, 100), 0.5F);
}

TEST(EventAligner, HomographyAgreesWithPointMapping) {
  EventAligner::Params p;
  p.event_size = {64, 48};
  p.rgb_size = cv::Size(200, 150);
  p.transform = cv::Matx33d(2.2, 0.1, 15,   //
                            -0.05, 2.4, 8,  //
                            0.0004, 0.0002, 1);
  const EventAligner aligner(p);
  for (int y = 2; y < 46; y += 7) {
    for (int x = 2; x < 62; x += 9) {
      cv::Mat frame(48, 64, CV_8UC1, cv::Scalar(kPixelNone));
      frame.at<std::uint8_t>(y, x) = kPixelOn;
      cv::Mat out;
      aligner.warp(frame, out);
      const auto q = aligner.map_event(ev(0, x, y));
      ASSERT_TRUE(q.has_value());
      const cv::Point2d h = *aligner.map_point({double(x), double(y)});
      EXPECT_NEAR(q->x, h.x, 1e-3);
      EXPECT_NEAR(q->y, h.y, 1e-3);
      const int u = static_cast<int>(std::lround(q->x));
      const int v = static_cast<int>(std::lround(q->y));
      // Scale > 1 everywhere: the pixel's image contains the rounded mapped centre.
      EXPECT_EQ(out.at<std::uint8_t>(v, u), kPixelOn) << x << "," << y;
      EXPECT_GE(cv::countNonZero(out == kPixelOn), 4);
    }
  }
}

TEST(EventAligner, UndistortionIsConsistentBetweenFramesAndPoints) {
  EventAligner::Params p;
  p.event_size = {640, 480};
  p.rgb_size = cv::Size(640, 480);
  p.camera_matrix = cv::Matx33d(600, 0, 320, 0, 600, 240, 0, 0, 1);
  p.distortion = {-0.25, 0.08, 0.001, -0.0005, 0.0};
  const EventAligner aligner(p);
  // Undistortion moves corner pixels outwards (barrel distortion corrected).
  const cv::Point2f corner = *aligner.map_event(ev(0, 10, 10));
  EXPECT_LT(corner.x, 10.0F);
  EXPECT_LT(corner.y, 10.0F);
  const cv::Point2f centre = *aligner.map_event(ev(0, 320, 240));
  EXPECT_NEAR(centre.x, 320.0F, 0.05F);
  EXPECT_NEAR(centre.y, 240.0F, 0.05F);
  int checked = 0;
  int total = 0;
  for (int y = 20; y < 470; y += 41) {
    for (int x = 20; x < 630; x += 47) {
      ++total;
      cv::Mat frame(480, 640, CV_8UC1, cv::Scalar(kPixelNone));
      frame.at<std::uint8_t>(y, x) = kPixelOff;
      cv::Mat out;
      aligner.warp(frame, out);
      const cv::Point2f q = *aligner.map_event(ev(0, x, y));
      // Where the frame put the pixel: within one pixel of the mapped point.
      cv::Point loc(-1, -1);
      cv::minMaxLoc(out, nullptr, nullptr, &loc, nullptr);
      if (out.at<std::uint8_t>(loc) != kPixelOff) continue;  // squeezed out by the resampling
      ++checked;
      EXPECT_LE(std::abs(static_cast<float>(loc.x) - q.x), 1.0F) << x << "," << y;
      EXPECT_LE(std::abs(static_cast<float>(loc.y) - q.y), 1.0F) << x << "," << y;
    }
  }
  EXPECT_GE(checked, total * 9 / 10);
  // undistort() with no distortion is the identity.
  EventAligner::Params id;
  id.event_size = {64, 48};
  id.rgb_size = cv::Size(64, 48);
  const EventAligner identity(id);
  cv::Mat frame;
  render_polarity(testing::random_events(500, 64, 48, 2, 8), id.event_size, frame);
  cv::Mat a, b;
  identity.undistort(frame, a);
  identity.warp(frame, b);
  EXPECT_EQ(cv::countNonZero(a != frame), 0);
  EXPECT_EQ(cv::countNonZero(b != frame), 0);
}

TEST(EventAligner, ValidateNamesKeys) {
  EventAligner::Params p;
  p.distortion = {0.1, 0.2, 0.3};
  p.transform = cv::Matx33d::zeros();
  p.camera_matrix = cv::Matx33d(-1, 0, 0, 0, 1, 0, 0, 0, 1);
  const config::Issues issues = p.validate();
  ASSERT_EQ(issues.size(), 3U);
  EXPECT_EQ(issues[0].key, "alignment.camera_matrix");
  EXPECT_EQ(issues[1].key, "alignment.distortion");
  EXPECT_EQ(issues[2].key, "alignment.transform");
}

}  // namespace
}  // namespace evfuse::events
