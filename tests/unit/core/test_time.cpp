#include <gtest/gtest.h>

#include "evfuse/core/event.hpp"
#include "evfuse/core/result.hpp"
#include "evfuse/core/time.hpp"

namespace evfuse {

TEST(Time, WireRoundTrip) {
  const Timestamp t = from_wire_ns(1'765'000'000'123'456'789ULL);
  EXPECT_EQ(to_wire_ns(t), 1'765'000'000'123'456'789ULL);
}

TEST(Time, SecondsToNanoseconds) {
  EXPECT_EQ(seconds_to_ns(0.005).count(), 5'000'000);
  EXPECT_EQ(seconds_to_ns(2.0).count(), 2'000'000'000);
}

TEST(Time, CommonClockIsEpochBased) {
  // 2020-01-01 < now < 2100-01-01 on a sane host clock.
  const auto ns = to_wire_ns(CommonClock::now());
  EXPECT_GT(ns, 1'577'836'800'000'000'000ULL);
  EXPECT_LT(ns, 4'102'444'800'000'000'000ULL);
}

TEST(Event, LayoutIsSixteenBytes) { EXPECT_EQ(sizeof(Event), 16u); }

TEST(ResultType, HoldsValueOrError) {
  Result<int> good = 7;
  Result<int> bad = Error{"boom"};
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(good.value(), 7);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "boom");
}

}  // namespace evfuse
