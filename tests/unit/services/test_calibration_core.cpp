// The calibration service's core without DDS: the intake window (sensor-time mapping of RGB
// frames, max_fps, window fill, job and check cuts, timeline restart) and the drift monitor.

#include <gtest/gtest.h>

#include <vector>

#include "drift_monitor.hpp"
#include "window.hpp"

namespace evfuse::calibration {
namespace {

constexpr std::uint64_t kOrigin = 1'000'000'000'000ULL;  // common clock, ns

/// @brief Packets of 1 ms at real time, from sensor time `from_ms`, one event each.
void feed_packets(CalibrationWindow& w, int from_ms, int to_ms, std::uint64_t origin = kOrigin) {
  for (int ms = from_ms; ms < to_ms; ++ms) {
    const Event e{Microseconds(ms * 1000), 1, 1, Polarity::kOn};
    w.add_packet(origin + static_cast<std::uint64_t>(ms) * 1'000'000ULL, Microseconds(ms * 1000),
                 Microseconds(ms * 1000 + 1000), {640, 480}, std::vector<Event>{e});
  }
}

cv::Mat frame() { return cv::Mat(6, 8, CV_8UC3, cv::Scalar(1, 2, 3)); }

WindowParams params() { return {std::chrono::seconds(1), 25, Nanoseconds(0), 16}; }

TEST(CalibrationWindow, FramesWaitForANewerPacketThenMapToSensorTime) {
  CalibrationWindow w(params());
  feed_packets(w, 0, 100);
  w.add_frame(frame(), kOrigin + 40'000'000ULL);   // 40 ms: mapped
  w.add_frame(frame(), kOrigin + 200'000'000ULL);  // 200 ms: no packet yet
  EXPECT_EQ(w.map_pending(), 1U);
  EXPECT_EQ(w.frames(), 1U);
  EXPECT_EQ(w.pending(), 1U);
  EXPECT_EQ(w.first_frame_t(), Microseconds(40'000));
  feed_packets(w, 100, 201);
  EXPECT_EQ(w.map_pending(), 1U);
  EXPECT_EQ(w.rgb_size(), cv::Size(8, 6));
  EXPECT_EQ(w.sensor(), (SensorSize{640, 480}));
}

TEST(CalibrationWindow, MaxFpsSkipsFramesTooCloseToThePreviousOne) {
  CalibrationWindow w(params());  // 25 fps: frames closer than 36 ms are skipped
  feed_packets(w, 0, 500);
  std::size_t kept = 0;
  for (int ms = 0; ms < 400; ms += 20) {
    w.add_frame(frame(), kOrigin + static_cast<std::uint64_t>(ms) * 1'000'000ULL);
    kept += w.map_pending();
  }
  EXPECT_EQ(kept, 10U);  // every second 50 Hz frame
  EXPECT_EQ(w.frames(), 10U);
}

TEST(CalibrationWindow, PendingQueueKeepsTheNewestFrames) {
  CalibrationWindow w(params());
  std::size_t dropped = 0;
  for (int i = 0; i < 20; ++i) dropped += w.add_frame(frame(), kOrigin + i);
  EXPECT_EQ(dropped, 4U);
  EXPECT_EQ(w.pending(), 16U);
}

TEST(CalibrationWindow, FullWindowMakesAJobWithEventsFrom100MsBeforeItsFirstFrame) {
  CalibrationWindow w(params());
  feed_packets(w, 0, 1500);
  for (int ms = 0; ms < 1400; ms += 40) {
    w.add_frame(frame(), kOrigin + static_cast<std::uint64_t>(ms) * 1'000'000ULL);
    w.map_pending();
  }
  ASSERT_TRUE(w.full());
  const auto job = w.make_job();
  ASSERT_FALSE(job->frames.empty());
  EXPECT_EQ(job->frames.back().t, Microseconds(1'360'000));
  EXPECT_EQ(job->frames.front().t, Microseconds(360'000));  // newest - 1 s
  EXPECT_EQ(job->frames.size(), 26U);
  EXPECT_EQ(job->events.front().t, Microseconds(260'000));
  EXPECT_EQ(job->events.back().t, Microseconds(1'499'000));
  EXPECT_EQ(job->stamp_ns, kOrigin + 1'360'000'000ULL);
  EXPECT_EQ(job->sensor, (SensorSize{640, 480}));
  const auto check = w.make_check(10, Microseconds(5000));
  ASSERT_TRUE(check.has_value());
  EXPECT_EQ(check->frames.size(), 10U);
  EXPECT_EQ(check->events.front().t, check->frames.front().t - Microseconds(5000));
}

TEST(CalibrationWindow, NotFullBeforeTheWindowIsCovered) {
  CalibrationWindow w(params());
  feed_packets(w, 0, 600);
  for (int ms = 0; ms < 500; ms += 40) {
    w.add_frame(frame(), kOrigin + static_cast<std::uint64_t>(ms) * 1'000'000ULL);
  }
  w.map_pending();
  EXPECT_FALSE(w.full());
  EXPECT_FALSE(CalibrationWindow(params()).make_check(4, Microseconds(0)).has_value());
}

TEST(CalibrationWindow, SensorTimeGoingBackRestartsTheBuffers) {
  CalibrationWindow w(params());
  feed_packets(w, 0, 3000);
  for (int ms = 0; ms < 2900; ms += 40) {
    w.add_frame(frame(), kOrigin + static_cast<std::uint64_t>(ms) * 1'000'000ULL);
  }
  w.map_pending();
  ASSERT_GT(w.frames(), 0U);
  // Frames queued before the restart: one of the old run, one of the new.
  w.add_frame(frame(), kOrigin + 1'000'000'000ULL);
  const std::uint64_t new_origin = kOrigin + 10'000'000'000ULL;
  w.add_frame(frame(), new_origin + 5'000'000ULL);
  const PacketIntake r = w.add_packet(new_origin, Microseconds(0), Microseconds(1000), {640, 480},
                                      std::vector<Event>{{Microseconds(10), 2, 2, Polarity::kOn}});
  EXPECT_TRUE(r.restarted);
  EXPECT_EQ(r.accepted, 1U);
  EXPECT_EQ(w.frames(), 0U);
  EXPECT_EQ(w.events(), 1U);
  EXPECT_EQ(w.pending(), 1U);  // the old run's queued frame is gone
  feed_packets(w, 1, 20, new_origin);
  EXPECT_EQ(w.map_pending(), 1U);
  EXPECT_EQ(w.make_check(3, Microseconds(0)), std::nullopt);
}

calib::AlignmentScore score(double s) { return {s, 4, 100}; }

TEST(DriftMonitor, BaselineLowConfirmedDriftAndRecovery) {
  DriftMonitor m({0.5, 2});
  EXPECT_EQ(m.process(score(0.9)), DriftVerdict::kIgnored);  // nothing published
  EXPECT_EQ(m.state(), DriftState::kNone);
  m.published();
  EXPECT_EQ(m.state(), DriftState::kOk);
  EXPECT_EQ(m.process(std::nullopt), DriftVerdict::kIgnored);  // no traffic
  EXPECT_EQ(m.process(score(0.8)), DriftVerdict::kBaseline);
  EXPECT_DOUBLE_EQ(*m.baseline(), 0.8);
  EXPECT_EQ(m.process(score(0.4)), DriftVerdict::kAligned);  // 0.4 >= 0.5 x 0.8
  EXPECT_EQ(m.process(score(0.3)), DriftVerdict::kLow);
  EXPECT_EQ(m.state(), DriftState::kOk);
  EXPECT_EQ(m.process(score(0.45)), DriftVerdict::kAligned);  // resets the count
  EXPECT_EQ(m.low_checks(), 0);
  EXPECT_EQ(m.process(score(0.1)), DriftVerdict::kLow);
  EXPECT_EQ(m.process(score(0.1)), DriftVerdict::kDrift);
  EXPECT_EQ(m.state(), DriftState::kDrift);
  EXPECT_EQ(m.process(score(0.1)), DriftVerdict::kLow);  // reported once
  EXPECT_DOUBLE_EQ(m.score(), 0.1);
  EXPECT_EQ(m.process(score(0.7)), DriftVerdict::kRecovered);
  EXPECT_EQ(m.state(), DriftState::kOk);
}

TEST(DriftMonitor, ANewPublicationTakesANewBaseline) {
  DriftMonitor m({0.5, 1});
  m.published();
  m.process(score(0.8));
  EXPECT_EQ(m.process(score(0.1)), DriftVerdict::kDrift);
  m.published();
  EXPECT_EQ(m.state(), DriftState::kOk);
  EXPECT_FALSE(m.baseline().has_value());
  EXPECT_EQ(m.process(score(0.2)), DriftVerdict::kBaseline);
  EXPECT_EQ(m.process(score(0.15)), DriftVerdict::kAligned);
  EXPECT_STREQ(to_string(m.state()), "ok");
}

}  // namespace
}  // namespace evfuse::calibration
