#include "evfuse/events/accumulator.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "synthetic.hpp"

namespace evfuse::events {
namespace {

using testing::ev;

bool same_image(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  cv::Mat diff;
  cv::compare(a, b, diff, cv::CMP_NE);
  return cv::countNonZero(diff) == 0;
}

TEST(RenderPolarity, PixelExactWithInclusiveStartExclusiveEnd) {
  const SensorSize s{8, 6};
  const Microseconds T{10'000};
  const Microseconds W{5'000};
  const std::vector<Event> stream{
      ev(4'999, 0, 0),                  // before the window start: excluded
      ev(5'000, 1, 0),                  // exactly T - W: included
      ev(6'000, 2, 1, Polarity::kOff),  // OFF -> 0
      ev(7'000, 3, 2),                  // ON, then OFF at the same pixel: the last wins
      ev(8'000, 3, 2, Polarity::kOff),
      ev(8'500, 4, 2, Polarity::kOff),  // OFF, then ON: the last wins
      ev(9'000, 4, 2),
      ev(9'999, 7, 5),   // last microsecond of the window: included
      ev(10'000, 6, 5),  // exactly T: excluded (belongs to the next frame)
      ev(10'500, 5, 5),
      ev(10'500, 9, 1),  // off-sensor
  };
  const std::span<const Event> win = events_in_window(stream, T, W);
  EXPECT_EQ(win.size(), 7U);
  cv::Mat img;
  render_polarity(win, s, img);
  cv::Mat expected(6, 8, CV_8UC1, cv::Scalar(127));
  expected.at<std::uint8_t>(0, 1) = 255;
  expected.at<std::uint8_t>(1, 2) = 0;
  expected.at<std::uint8_t>(2, 3) = 0;
  expected.at<std::uint8_t>(2, 4) = 255;
  expected.at<std::uint8_t>(5, 7) = 255;
  EXPECT_TRUE(same_image(img, expected)) << img;
}

TEST(RenderBinary, DilationThenMedian) {
  const SensorSize s{9, 9};
  // One isolated event: dilation makes a 3x3 block, the 3x3 median keeps its plus-shaped core.
  cv::Mat img;
  render_binary(std::vector<Event>{ev(0, 4, 4, Polarity::kOff)}, s, img);
  cv::Mat expected = cv::Mat::zeros(9, 9, CV_8UC1);
  expected.at<std::uint8_t>(4, 4) = 255;
  expected.at<std::uint8_t>(3, 4) = 255;
  expected.at<std::uint8_t>(5, 4) = 255;
  expected.at<std::uint8_t>(4, 3) = 255;
  expected.at<std::uint8_t>(4, 5) = 255;
  EXPECT_TRUE(same_image(img, expected)) << img;

  // Random events: equals the OpenCV pipeline step by step.
  const std::vector<Event> ev_random = testing::random_events(300, 40, 30, 3, 11);
  render_binary(ev_random, {40, 30}, img);
  cv::Mat raw = cv::Mat::zeros(30, 40, CV_8UC1), dil, med;
  for (const Event& e : ev_random) raw.at<std::uint8_t>(e.y, e.x) = 255;
  cv::dilate(raw, dil, cv::Mat::ones(3, 3, CV_8UC1));
  cv::medianBlur(dil, med, 3);
  EXPECT_TRUE(same_image(img, med));
}

TEST(RenderTimeSurface, ExponentialDecayOfTheLastEvent) {
  const SensorSize s{4, 4};
  const std::vector<Event> in{ev(1'000, 0, 0), ev(3'000, 1, 1, Polarity::kOff),
                              ev(2'000, 2, 2, Polarity::kOff), ev(4'000, 2, 2)};
  cv::Mat img;
  render_time_surface(in, s, Microseconds{5'000}, Microseconds{2'000}, true, img);
  ASSERT_EQ(img.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(img.at<float>(0, 0), static_cast<float>(std::exp(-2.0)));
  EXPECT_FLOAT_EQ(img.at<float>(1, 1), -static_cast<float>(std::exp(-1.0)));
  EXPECT_FLOAT_EQ(img.at<float>(2, 2), static_cast<float>(std::exp(-0.5)));
  EXPECT_EQ(img.at<float>(3, 3), 0.0F);
  render_time_surface(in, s, Microseconds{5'000}, Microseconds{2'000}, false, img);
  EXPECT_FLOAT_EQ(img.at<float>(1, 1), static_cast<float>(std::exp(-1.0)));
}

Accumulator::Params fixed_rate(FrameKind kind) {
  Accumulator::Params p;
  p.sensor = {32, 24};
  p.kind = kind;
  p.window = Microseconds{5'000};
  p.period = Microseconds{4'000};  // overlapping windows
  p.phase = Microseconds{1'000};
  return p;
}

TEST(Accumulator, FixedRateScheduleAndContent) {
  const std::vector<Event> in = testing::random_events(20'000, 32, 24, 10, 3);  // t 1000..~101k
  Accumulator acc(fixed_rate(FrameKind::kPolarity));
  std::vector<Frame> frames;
  acc.push(in, frames);
  ASSERT_FALSE(frames.empty());
  // First tick: the first phase + k * period after the first event.
  EXPECT_EQ(frames.front().t, Microseconds{5'000});
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].t, Microseconds{5'000 + 4'000 * static_cast<std::int64_t>(i)});
    EXPECT_LE(frames[i].t, in.back().t);
    EXPECT_TRUE(frames[i].complete);
    const std::span<const Event> win = events_in_window(in, frames[i].t, Microseconds{5'000});
    EXPECT_EQ(frames[i].event_count, win.size());
    cv::Mat expected;
    render_polarity(win, {32, 24}, expected);
    EXPECT_TRUE(same_image(frames[i].image, expected)) << "frame " << i;
  }
  // The tick after the last event is emitted by flush().
  const Microseconds last = frames.back().t;
  std::vector<Frame> tail;
  EXPECT_EQ(acc.flush(last + Microseconds{4'000}, tail), 1U);
  ASSERT_EQ(tail.size(), 1U);
  EXPECT_EQ(tail[0].t, last + Microseconds{4'000});
}

TEST(Accumulator, PacketSplitInvariance) {
  const std::vector<Event> in = testing::random_events(30'000, 32, 24, 10, 4);
  for (FrameKind kind : {FrameKind::kPolarity, FrameKind::kBinary, FrameKind::kTimeSurface}) {
    Accumulator whole(fixed_rate(kind));
    std::vector<Frame> expected;
    whole.push(in, expected);
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
      Accumulator split(fixed_rate(kind));
      std::vector<Frame> got;
      for (std::span<const Event> part : testing::random_split(in, seed)) split.push(part, got);
      ASSERT_EQ(got.size(), expected.size());
      for (std::size_t i = 0; i < got.size(); ++i) {
        EXPECT_EQ(got[i].t, expected[i].t);
        EXPECT_EQ(got[i].event_count, expected[i].event_count);
        EXPECT_TRUE(same_image(got[i].image, expected[i].image));
      }
    }
  }
}

TEST(Accumulator, RequestedTimesAreEmittedOnceTheStreamPassesThem) {
  Accumulator::Params p;
  p.sensor = {8, 8};
  Accumulator acc(p);
  const std::vector<Microseconds> rgb_times{Microseconds{10'000}, Microseconds{6'000}};
  acc.request(rgb_times);  // any order
  std::vector<Frame> out;
  acc.push(std::vector<Event>{ev(1'000, 0, 0), ev(5'999, 1, 1)}, out);
  EXPECT_TRUE(out.empty());  // an event at 5999 does not prove that 5999..6000 is complete
  acc.push(std::vector<Event>{ev(6'000, 2, 2, Polarity::kOff)}, out);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].t, Microseconds{6'000});
  EXPECT_EQ(out[0].event_count, 2U);  // 1000 and 5999; 6000 is at T, excluded
  EXPECT_EQ(out[0].image.at<std::uint8_t>(0, 0), 255);
  EXPECT_EQ(out[0].image.at<std::uint8_t>(2, 2), 127);
  acc.flush(Microseconds{9'999}, out);
  EXPECT_EQ(out.size(), 1U);
  acc.flush(Microseconds{10'000}, out);
  ASSERT_EQ(out.size(), 2U);
  EXPECT_EQ(out[1].event_count, 2U);  // 5999 and 6000; 1000 < 10000 - 5000
  EXPECT_EQ(out[1].image.at<std::uint8_t>(0, 0), 127);
  EXPECT_EQ(out[1].image.at<std::uint8_t>(2, 2), 0);
  EXPECT_EQ(acc.pending_requests(), 0U);
}

TEST(Accumulator, LateRequestsWithinRetentionAreComplete) {
  Accumulator::Params p;
  p.sensor = {8, 8};
  p.retention = Microseconds{20'000};
  Accumulator acc(p);
  std::vector<Event> in;
  for (std::int64_t t = 0; t <= 100'000; t += 100) in.push_back(ev(t, 3, 3));
  std::vector<Frame> out;
  acc.push(in, out);
  acc.request(Microseconds{80'000});  // 100000 - 20000: still fully retained
  acc.request(Microseconds{50'000});  // older than the retention
  acc.flush(Microseconds{100'000}, out);
  ASSERT_EQ(out.size(), 2U);
  EXPECT_EQ(out[0].t, Microseconds{50'000});
  EXPECT_FALSE(out[0].complete);
  EXPECT_EQ(out[1].t, Microseconds{80'000});
  EXPECT_TRUE(out[1].complete);
  EXPECT_EQ(out[1].event_count, 50U);
}

TEST(Accumulator, SkipEmptyFrames) {
  Accumulator::Params p;
  p.sensor = {8, 8};
  p.period = Microseconds{5'000};
  p.skip_empty = true;
  Accumulator acc(p);
  std::vector<Frame> out;
  // Events at 1000 and 3'600'000'000 (an hour later): only the two frames holding them.
  acc.push(std::vector<Event>{ev(1'000, 0, 0), ev(3'600'000'000, 1, 1)}, out);
  acc.flush(Microseconds{3'600'010'000}, out);
  ASSERT_EQ(out.size(), 2U);
  EXPECT_EQ(out[0].t, Microseconds{5'000});
  EXPECT_EQ(out[1].t, Microseconds{3'600'005'000});
  p.skip_empty = false;
  Accumulator all(p);
  out.clear();
  all.push(std::vector<Event>{ev(1'000, 0, 0), ev(21'000, 1, 1)}, out);
  EXPECT_EQ(out.size(), 4U);  // 5000, 10000, 15000, 20000 (three of them gray)
  EXPECT_EQ(cv::countNonZero(out[1].image != 127), 0);
}

TEST(Accumulator, ValidateNamesKeys) {
  Accumulator::Params p;
  p.window = Microseconds{0};
  p.period = Microseconds{-1};
  const config::Issues issues = p.validate();
  ASSERT_EQ(issues.size(), 2U);
  EXPECT_EQ(issues[0].key, "accumulator.window_s");
  EXPECT_EQ(issues[1].key, "accumulator.period_s");
}

}  // namespace
}  // namespace evfuse::events
