// Round trips of every IDL type through evfuse/wire: header, event and trigger packets,
// extrinsic calibration, detections, fused objects, health.

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "evfuse/wire/detections.hpp"
#include "evfuse/wire/event_packet.hpp"
#include "evfuse/wire/extrinsic.hpp"
#include "evfuse/wire/health.hpp"

namespace evfuse::wire {
namespace {

TEST(WireHeader, RoundTripAndPaddingZeroed) {
  msg::SampleHeader h;
  h.reserved(123);
  const Meta m{from_wire_ns(1'700'000'000'000'000'001ULL), 99, 4};
  to_msg(m, h);
  EXPECT_EQ(h.reserved(), 0U);
  EXPECT_EQ(from_msg(h), m);
}

TEST(WireEventPacket, RoundTripAndMalformedPackets) {
  std::vector<Event> events = {{Microseconds(10), 1, 2, Polarity::kOn},
                               {Microseconds(11), 639, 479, Polarity::kOff},
                               {Microseconds(12), 5, 6, Polarity::kOn}};
  auto m = std::make_unique<msg::EventPacket>();
  const Meta meta{from_wire_ns(1000), 7, 3};
  to_msg(events::Slice{Microseconds(10), Microseconds(1010), events}, {640, 480}, meta, 5, *m);
  std::vector<Event> back = {events[0]};  // appends
  const auto info = from_msg(*m, back);
  ASSERT_TRUE(info.has_value());
  ASSERT_EQ(back.size(), 4U);
  EXPECT_EQ(std::vector<Event>(back.begin() + 1, back.end()), events);
  EXPECT_EQ(info->meta, meta);
  EXPECT_EQ(info->t_begin, Microseconds(10));
  EXPECT_EQ(info->t_end, Microseconds(1010));
  EXPECT_EQ(info->geometry, (SensorSize{640, 480}));
  EXPECT_EQ(info->dropped, 5U);
  m->count(EVFUSE_EVENT_PACKET_CAPACITY + 1);
  EXPECT_FALSE(from_msg(*m, back).has_value());
  m->count(3);
  m->width(0);
  EXPECT_FALSE(from_msg(*m, back).has_value());
  m->width(70000);
  EXPECT_FALSE(from_msg(*m, back).has_value());
  EXPECT_EQ(back.size(), 4U);  // nothing appended by refused packets
}

TEST(WireTriggers, RoundTripAndCapacity) {
  std::vector<TriggerEvent> edges;
  for (int i = 0; i < 300; ++i) {
    edges.push_back(
        {Microseconds(i), static_cast<std::uint8_t>(i % 2), static_cast<std::uint8_t>(i % 3 == 0)});
  }
  auto m = std::make_unique<msg::TriggerPacket>();
  EXPECT_EQ(to_msg(edges, {from_wire_ns(5), 1, 0}, *m), EVFUSE_TRIGGER_PACKET_CAPACITY);
  std::vector<TriggerEvent> back;
  ASSERT_TRUE(from_msg(*m, back).has_value());
  EXPECT_EQ(back, std::vector<TriggerEvent>(edges.begin(), edges.begin() + 256));
  m->count(EVFUSE_TRIGGER_PACKET_CAPACITY + 1);
  EXPECT_FALSE(from_msg(*m, back).has_value());
}

// Moved from the calibration service's conversion test (same values).
TEST(WireExtrinsic, RoundTripAndStatus) {
  Extrinsic e;
  e.meta = {from_wire_ns(77), 3, 9};
  e.transform = geometry::EventToRgb(geometry::TransformModel::kHomography,
                                     cv::Matx33d(1.5, 0.1, 20, -0.1, 1.4, 30, 1e-5, 2e-5, 1));
  e.reprojection_error_px = 1.25;
  e.quality = CalibrationQuality::kRefined;
  e.inliers = 321;
  e.event_size = {640, 480};
  e.rgb_size = {960, 600};
  msg::ExtrinsicCalibration m;
  to_msg(e, m);
  for (std::size_t k = 0; k < 9; ++k) EXPECT_EQ(m.transform()[k], e.transform.matrix().val[k]);
  EXPECT_EQ(m.status(), EVFUSE_CALIB_STATUS_REFINED);
  EXPECT_EQ(m.inliers(), 321u);
  EXPECT_DOUBLE_EQ(m.reprojection_error_px(), 1.25);
  EXPECT_EQ(m.header().stamp_ns(), 77u);
  EXPECT_EQ(m.header().seq(), 3u);
  EXPECT_EQ(m.event_width(), 640u);
  EXPECT_EQ(m.rgb_height(), 600u);
  const Extrinsic back = from_msg(m);
  EXPECT_EQ(back.transform, e.transform);
  EXPECT_EQ(back.meta, e.meta);
  EXPECT_EQ(back.quality, CalibrationQuality::kRefined);
  EXPECT_EQ(back.rgb_size, e.rgb_size);
  e.quality = CalibrationQuality::kCoarse;
  to_msg(e, m);
  EXPECT_EQ(m.status(), EVFUSE_CALIB_STATUS_COARSE);
  const geometry::EventToRgb affine(geometry::TransformModel::kAffine,
                                    cv::Matx33d(2, 0, 1, 0, 2, 3, 0, 0, 1));
  e.transform = affine;
  to_msg(e, m);
  EXPECT_EQ(from_msg(m).transform, affine);  // an exact (0, 0, 1) last row reads as affine
  m.status(42);
  EXPECT_EQ(from_msg(m).quality, CalibrationQuality::kNone);
}

TEST(WireDetections, RoundTripTruncationAndMalformed) {
  DetectionList list{{from_wire_ns(10), 2, 1}, kSourceEvents, {}};
  for (int i = 0; i < 600; ++i) {
    list.detections.push_back(
        {{static_cast<float>(i), 2.f, 3.f, 4.f}, 0.5f, static_cast<std::uint32_t>(i % 7)});
  }
  auto m = std::make_unique<msg::DetectionList>();
  EXPECT_EQ(to_msg(list, *m), EVFUSE_MAX_DETECTIONS);
  const auto back = from_msg(*m);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->source, kSourceEvents);
  EXPECT_EQ(back->meta, list.meta);
  EXPECT_EQ(back->detections,
            std::vector<Detection>(list.detections.begin(), list.detections.begin() + 512));
  m->count(EVFUSE_MAX_DETECTIONS + 1);
  EXPECT_FALSE(from_msg(*m).has_value());
}

TEST(WireFusedObjects, RoundTrip) {
  FusedObjectList list{{from_wire_ns(10), 2, 1}, {}};
  list.objects.push_back(
      {1234567890123ULL, 2, 0.9f, {10, 20, 30, 40}, -1.5f, 2.5f, kSourceRgb | kSourceEvents, 17});
  list.objects.push_back({5, 0, 0.1f, {0, 0, 1, 1}, 0, 0, kSourceBlended, 0});
  auto m = std::make_unique<msg::FusedObjectList>();
  EXPECT_EQ(to_msg(list, *m), 2U);
  const auto back = from_msg(*m);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->objects, list.objects);
  m->count(EVFUSE_MAX_OBJECTS + 1);
  EXPECT_FALSE(from_msg(*m).has_value());
}

TEST(WireHealth, RoundTripAndStringBounds) {
  HealthReport r;
  r.meta = {from_wire_ns(99), 4, 0};
  r.service = std::string(80, 's');
  r.state = "degraded";
  r.period_s = 1;
  r.rate_hz = 50;
  r.latency_p50_ms = 0.5;
  r.latency_p99_ms = 2;
  r.processed = 10;
  r.drops = 1;
  r.errors = 2;
  r.overwritten = 3;
  r.detail = std::string(300, 'd');
  msg::ServiceHealth m;
  to_msg(r, m);
  const HealthReport back = from_msg(m);
  EXPECT_EQ(back.service, std::string(64, 's'));
  EXPECT_EQ(back.detail, std::string(255, 'd'));
  EXPECT_EQ(back.state, "degraded");
  EXPECT_EQ(back.meta, r.meta);
  EXPECT_EQ(back.drops, 1U);
  EXPECT_EQ(back.overwritten, 3U);
  EXPECT_DOUBLE_EQ(back.latency_p99_ms, 2);
}

}  // namespace
}  // namespace evfuse::wire
