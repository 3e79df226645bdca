// TimeMap: common clock <-> event sensor time from packet stamps, exact for replays at any
// speed, in both directions.

#include <gtest/gtest.h>

#include "evfuse/core/time_map.hpp"

namespace evfuse {
namespace {

TEST(TimeMap, InterpolatesAndExtrapolatesAtTheReplaySpeed) {
  TimeMap map(Microseconds(100'000));
  EXPECT_FALSE(map.to_sensor(5).has_value());
  // Replay at speed 0.25: 1 ms of sensor time every 4 ms on the common clock.
  const std::uint64_t origin = 1'000'000'000'000ULL;
  for (int i = 0; i <= 3000; ++i) {
    map.add(origin + static_cast<std::uint64_t>(i) * 4'000'000ULL, Microseconds(i * 1000));
  }
  EXPECT_EQ(map.newest_stamp(), origin + 3000ULL * 4'000'000ULL);
  EXPECT_EQ(*map.to_sensor(origin + 1'234'000'000ULL), Microseconds(308'500));
  EXPECT_EQ(*map.to_sensor(origin + 12'004'000'000ULL), Microseconds(3'001'000));  // after newest
  EXPECT_EQ(*map.to_sensor(origin - 4'000'000ULL), Microseconds(-1000));           // before first
  map.add(origin, Microseconds(5));                                                // older: ignored
  EXPECT_EQ(*map.to_sensor(origin), Microseconds(0));
  map.reset();
  EXPECT_FALSE(map.to_sensor(origin).has_value());
}

TEST(TimeMap, OnePacketMapsAtRealTime) {
  TimeMap map;
  map.add(10'000'000, Microseconds(500));
  EXPECT_EQ(*map.to_sensor(12'000'000), Microseconds(2500));
}

TEST(TimeMap, ToCommonIsTheInverseAtTheReplaySpeed) {
  TimeMap map(Microseconds(100'000));
  EXPECT_FALSE(map.to_common(Microseconds(0)).has_value());
  const std::uint64_t origin = 1'000'000'000'000ULL;
  for (int i = 0; i <= 3000; ++i) {
    map.add(origin + static_cast<std::uint64_t>(i) * 4'000'000ULL, Microseconds(i * 1000));
  }
  EXPECT_EQ(*map.to_common(Microseconds(308'500)), origin + 1'234'000'000ULL);
  EXPECT_EQ(*map.to_common(Microseconds(3'001'000)), origin + 12'004'000'000ULL);
  EXPECT_EQ(*map.to_common(Microseconds(-1000)), origin - 4'000'000ULL);
}

TEST(TimeMap, SingleAnchorFollowsTheNewestPacket) {
  TimeMap map(Microseconds(0), 1);
  EXPECT_TRUE(map.add(10'000'000, Microseconds(500)));
  EXPECT_TRUE(map.add(20'000'000, Microseconds(10'000)));
  EXPECT_EQ(*map.to_sensor(21'000'000), Microseconds(11'000));
  EXPECT_EQ(*map.to_common(Microseconds(9'000)), 19'000'000U);
  EXPECT_FALSE(map.add(30'000'000, Microseconds(200)));  // sensor time went back: refused
  map.reset();
  EXPECT_TRUE(map.add(30'000'000, Microseconds(200)));
  EXPECT_EQ(*map.to_common(Microseconds(1200)), 31'000'000U);
}

}  // namespace
}  // namespace evfuse
