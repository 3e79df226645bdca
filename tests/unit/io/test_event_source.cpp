#include <filesystem>

#include <gtest/gtest.h>

#include "evfuse/io/event_source.hpp"

namespace evfuse::io {
namespace {

const std::filesystem::path kData = EVFUSE_SHARED_DATA_DIR "/events";

std::vector<Event> read_all(FileEventSource& s, std::size_t max_events) {
  std::vector<Event> ev;
  std::vector<TriggerEvent> trig;
  while (ev.size() < max_events) {
    auto r = s.next(ev, trig);
    EXPECT_TRUE(r.ok());
    if (!r.ok() || !r.value()) break;
  }
  return ev;
}

TEST(FileEventSource, ReplaysOnceWithoutLoop) {
  const auto file = kData / "gen3_640x480.evt2.raw";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "missing test data: " << file;
  auto s = FileEventSource::open({file, std::nullopt, {}, false, 4096});
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ((*s)->geometry(), (SensorSize{640, 480}));
  const auto ev = read_all(**s, 10'000'000);
  EXPECT_EQ(ev.size(), 539481u);
  EXPECT_EQ((*s)->passes(), 1u);
  EXPECT_EQ((*s)->errors(), 0u);
}

TEST(FileEventSource, LoopKeepsTimeIncreasing) {
  const auto file = kData / "gen3_640x480.evt2.raw";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "missing test data: " << file;
  auto s = FileEventSource::open({file, std::nullopt, {}, true, 1 << 16});
  ASSERT_TRUE(s.ok());
  const auto ev = read_all(**s, 2 * 539481 + 10);
  ASSERT_GE(ev.size(), 2 * 539481u);
  EXPECT_GE((*s)->passes(), 2u);
  for (std::size_t i = 1; i < ev.size(); ++i) ASSERT_LE(ev[i - 1].t, ev[i].t) << i;
  // Pass 2 repeats pass 1, shifted to start 1 ms after pass 1 ended (t 1317888..1367888 us).
  const Microseconds shift = ev[539480].t - ev[0].t + Microseconds(1000);
  EXPECT_EQ(shift, Microseconds(1367888 - 1317888 + 1000));
  for (std::size_t i = 0; i < 539481; i += 997) {
    EXPECT_EQ(ev[539481 + i].t, ev[i].t + shift);
    EXPECT_EQ(ev[539481 + i].x, ev[i].x);
  }
}

TEST(FileEventSource, MissingGeometryIsAnError) {
  const auto file = kData / "ncars_car_sample.dat";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "missing test data: " << file;
  auto s = FileEventSource::open({file, std::nullopt, {}, false, 4096});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("geometry"), std::string::npos);
  auto given = FileEventSource::open({file, std::nullopt, {120, 100}, false, 4096});
  ASSERT_TRUE(given.ok());
  EXPECT_EQ(read_all(**given, 100000).size(), 2009u);
}

TEST(FileEventSource, MissingFileIsAnError) {
  auto s = FileEventSource::open({"/nonexistent/x.raw", std::nullopt, {}, false, 4096});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("/nonexistent/x.raw"), std::string::npos);
}

}  // namespace
}  // namespace evfuse::io
