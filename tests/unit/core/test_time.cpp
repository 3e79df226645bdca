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

#include <vector>

#include "evfuse/core/checksum.hpp"

namespace evfuse {

TEST(Checksum, DetectsSingleByteChangeAnywhere) {
  std::vector<std::uint8_t> data(1000);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i * 7);
  const std::uint64_t ref = checksum64(data);
  EXPECT_EQ(ref, checksum64(data));
  for (std::size_t pos : {0u, 31u, 32u, 500u, 999u}) {
    auto copy = data;
    copy[pos] ^= 1;
    EXPECT_NE(checksum64(copy), ref) << pos;
  }
  EXPECT_NE(checksum64(std::span(data).first(999)), ref);
}

}  // namespace evfuse

#include "evfuse/core/replay_clock.hpp"

namespace evfuse {

TEST(ReplayClock, RealTimeAndSpeedFactor) {
  const auto steady0 = std::chrono::steady_clock::time_point(std::chrono::seconds(100));
  const Timestamp origin = from_wire_ns(1'000'000'000'000ULL);
  ReplayClock half(0.5);
  half.start(Microseconds(5000), origin, steady0);
  EXPECT_EQ(to_wire_ns(half.stamp(Microseconds(6000), origin)), 1'000'002'000'000ULL);
  EXPECT_EQ(*half.due(Microseconds(6000)), steady0 + std::chrono::milliseconds(2));
  ReplayClock fast(0.0);
  fast.start(Microseconds(0), origin, steady0);
  EXPECT_FALSE(fast.due(Microseconds(10)).has_value());
  const Timestamp now = from_wire_ns(2'000'000'000'000ULL);
  EXPECT_EQ(fast.stamp(Microseconds(10), now), now);
}

}  // namespace evfuse

#include "evfuse/core/stats.hpp"

namespace evfuse {

TEST(Stats, NearestRankQuantile) {
  std::vector<double> v;
  EXPECT_EQ(quantile(v, 0.5), 0.0);
  for (int i = 100; i >= 1; --i) v.push_back(i);
  EXPECT_EQ(quantile(v, 0.5), 51.0);
  EXPECT_EQ(quantile(v, 0.99), 99.0);
  EXPECT_EQ(quantile(v, 1.0), 100.0);
  EXPECT_EQ(quantile(v, 0.0), 1.0);
}

}  // namespace evfuse
