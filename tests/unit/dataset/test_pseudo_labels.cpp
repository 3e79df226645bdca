#include <gtest/gtest.h>

#include "evfuse/dataset/pseudo_labels.hpp"

namespace evfuse::dataset {
namespace {

// Event px -> RGB px: scale 1.5, shift (100, 50).
const cv::Matx33d kEventToRgb(1.5, 0, 100, 0, 1.5, 50, 0, 0, 1);
const SensorSize kSensor{640, 480};

TEST(MapBox, InverseOfAnAffineTransformIsExact) {
  const auto b = map_box({250, 200, 30, 15}, kEventToRgb.inv(), kSensor, 0.2);
  ASSERT_TRUE(b);
  EXPECT_NEAR(b->x, 100, 1e-4);
  EXPECT_NEAR(b->y, 100, 1e-4);
  EXPECT_NEAR(b->width, 20, 1e-4);
  EXPECT_NEAR(b->height, 10, 1e-4);
}

TEST(MapBox, ClipsToTheSensorAndDropsBoxesMostlyOutside) {
  // Event x from -10 to 30 (40 px), 75 % visible: clipped to [0, 30).
  const auto b = map_box({85, 200, 60, 15}, kEventToRgb.inv(), kSensor, 0.2);
  ASSERT_TRUE(b);
  EXPECT_NEAR(b->x, 0, 1e-4);
  EXPECT_NEAR(b->width, 30, 1e-4);
  // Event x from -30 to 10: 25 % visible, dropped at 0.3, kept at 0.2.
  EXPECT_FALSE(map_box({55, 200, 60, 15}, kEventToRgb.inv(), kSensor, 0.3));
  EXPECT_TRUE(map_box({55, 200, 60, 15}, kEventToRgb.inv(), kSensor, 0.2));
  EXPECT_FALSE(map_box({0, 0, 20, 20}, kEventToRgb.inv(), kSensor, 0.0));  // left of the view
}

TEST(MapBox, ACornerBehindTheHorizonDropsTheBox) {
  // w = 1 - x / 500: RGB x >= 500 maps behind the horizon.
  const cv::Matx33d rgb_to_event(1, 0, 0, 0, 1, 0, -1.0 / 500, 0, 1);
  EXPECT_TRUE(map_box({100, 100, 50, 50}, rgb_to_event, kSensor, 0.2));
  EXPECT_FALSE(map_box({480, 100, 50, 50}, rgb_to_event, kSensor, 0.2));
}

TEST(EventViewOverlap, WholePartialAndNone) {
  EXPECT_DOUBLE_EQ(event_view_overlap(kEventToRgb, kSensor, {1200, 900}), 1.0);
  // RGB 580 px wide: event x < (580 - 100) / 1.5 = 320 maps inside: half of the sensor.
  EXPECT_NEAR(event_view_overlap(kEventToRgb, kSensor, {580, 900}), 0.5, 1e-9);
  const cv::Matx33d far(1, 0, 5000, 0, 1, 0, 0, 0, 1);
  EXPECT_DOUBLE_EQ(event_view_overlap(far, kSensor, {1920, 1200}), 0.0);
}

TEST(ActivePixels, CountsPixelsThatAreNotBackgroundInsideTheClippedBox) {
  cv::Mat f(20, 30, CV_8UC1, cv::Scalar(127));
  f.at<std::uint8_t>(5, 5) = 255;
  f.at<std::uint8_t>(6, 7) = 0;
  f.at<std::uint8_t>(19, 29) = 255;
  EXPECT_EQ(active_pixels(f, {4, 4, 4, 4}), 2);
  EXPECT_EQ(active_pixels(f, {5.5f, 5.5f, 0.2f, 0.2f}), 1);  // the pixel the box touches
  EXPECT_EQ(active_pixels(f, {25, 15, 100, 100}), 1);
  EXPECT_EQ(active_pixels(f, {40, 40, 5, 5}), 0);
  EXPECT_EQ(active_pixels(cv::Mat(), {0, 0, 5, 5}), 0);
}

TEST(PseudoLabeler, ConfidenceMotionAndEventView) {
  PseudoLabelParams p;
  p.min_score = 0.8f;
  p.moving_fraction = 0.1;
  const PseudoLabeler labeler(p, kEventToRgb, kSensor);
  cv::Mat mask(900, 1200, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(250, 200, 30, 15)).setTo(255);  // all of box A moves
  mask(cv::Rect(400, 300, 3, 10)).setTo(255);   // 30 of 400 px of box B: 7.5 %
  const std::vector<Detection> dets = {
      {{400, 300, 20, 20}, 0.85f, 2},  // B: static
      {{250, 200, 30, 15}, 0.90f, 2},  // A: moving, in the event view
      {{10, 10, 20, 20}, 0.95f, 0},    // moving? no: outside the mask; also left of the view
      {{600, 300, 20, 20}, 0.79f, 5},  // below conf
  };
  mask(cv::Rect(10, 10, 20, 20)).setTo(255);  // C moves but is outside the event view
  const FrameLabels l = labeler.process(dets, mask);
  ASSERT_EQ(l.rgb.size(), 3u);
  EXPECT_FLOAT_EQ(l.rgb[0].score, 0.95f);  // by descending score
  EXPECT_FLOAT_EQ(l.rgb[1].score, 0.90f);
  EXPECT_TRUE(l.rgb[0].moving);
  EXPECT_TRUE(l.rgb[1].moving);
  EXPECT_FALSE(l.rgb[2].moving);
  EXPECT_NEAR(l.rgb[2].motion_fraction, 0.075, 1e-9);
  ASSERT_EQ(l.eb.size(), 1u);
  EXPECT_EQ(l.eb[0].rgb_index, 1u);
  EXPECT_EQ(l.eb[0].class_id, 2u);
  EXPECT_NEAR(l.eb[0].box.x, 100, 1e-4);
  EXPECT_NEAR(l.eb[0].box.width, 20, 1e-4);
}

TEST(PseudoLabeler, NoMaskMeansNothingMoves) {
  const PseudoLabeler labeler({}, kEventToRgb, kSensor);
  const std::vector<Detection> dets = {{{250, 200, 30, 15}, 0.9f, 2}};
  const FrameLabels l = labeler.process(dets, cv::Mat());
  ASSERT_EQ(l.rgb.size(), 1u);
  EXPECT_FALSE(l.rgb[0].moving);
  EXPECT_TRUE(l.eb.empty());
}

TEST(PseudoLabelParams, Ranges) {
  PseudoLabelParams p;
  EXPECT_TRUE(p.validate().empty());
  p.min_score = 0;
  p.moving_fraction = 1.5;
  const auto issues = p.validate();
  ASSERT_EQ(issues.size(), 2u);
  EXPECT_EQ(issues[0].key, "label.conf");
  EXPECT_EQ(issues[1].key, "label.moving_fraction");
}

}  // namespace
}  // namespace evfuse::dataset
