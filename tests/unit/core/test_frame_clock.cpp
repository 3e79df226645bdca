#include <gtest/gtest.h>

#include "evfuse/core/clock_offset.hpp"
#include "evfuse/core/frame_id.hpp"

namespace evfuse {

TEST(FrameIdUnwrapper, GigEWrapSkipsZeroAndKeepsSequenceContinuous) {
  FrameIdUnwrapper u({});
  std::uint64_t expected = 0;
  for (std::uint64_t id : {65533u, 65534u, 65535u, 1u, 2u}) {
    const FrameIdStep s = u.next(id);
    EXPECT_EQ(s.sequence, expected++);
    EXPECT_EQ(s.lost, 0u) << id;
    EXPECT_FALSE(s.restarted);
    EXPECT_EQ(s.wrapped, id == 1u);
  }
  EXPECT_EQ(u.wraps(), 1u);
}

TEST(FrameIdUnwrapper, CountsLostFramesAcrossTheWrap) {
  FrameIdUnwrapper u({});
  u.next(65534);
  const FrameIdStep s = u.next(3);  // 65535, 1, 2 missing
  EXPECT_EQ(s.lost, 3u);
  EXPECT_EQ(s.sequence, 4u);
  EXPECT_TRUE(s.wrapped);
  EXPECT_EQ(u.lost(), 3u);
}

TEST(FrameIdUnwrapper, BackwardsOrHugeJumpIsARestartNotLoss) {
  FrameIdUnwrapper u({});
  u.next(100);
  u.next(101);
  const FrameIdStep back = u.next(65400);  // counter reset by a restarted camera
  EXPECT_TRUE(back.restarted);
  EXPECT_EQ(back.lost, 0u);
  EXPECT_EQ(back.sequence, 2u);
  const FrameIdStep dup = u.next(65400);
  EXPECT_TRUE(dup.restarted);
  EXPECT_EQ(u.restarts(), 2u);
  EXPECT_EQ(u.lost(), 0u);
}

TEST(FrameIdUnwrapper, ResetStartsANewRunAndCountsARestart) {
  FrameIdUnwrapper u({});
  u.next(7);
  u.reset();
  const FrameIdStep s = u.next(65400);
  EXPECT_TRUE(s.restarted);
  EXPECT_EQ(s.sequence, 1u);
  EXPECT_EQ(u.next(65401).sequence, 2u);
}

TEST(FrameIdUnwrapper, SixtyFourBitIdsNeverWrap) {
  FrameIdUnwrapper u({64, false, 1000});
  u.next(0xFFFF'FFFF'FFFF'FFF0ull);
  const FrameIdStep s = u.next(0xFFFF'FFFF'FFFF'FFF2ull);
  EXPECT_EQ(s.lost, 1u);
  EXPECT_FALSE(s.wrapped);
}

TEST(ClockOffsetEstimator, TakesTheMinimumDelayAndFollowsDrift) {
  ClockOffsetEstimator e({4});
  const Nanoseconds true_offset{1'000'000'000'000};
  const std::int64_t delays_us[] = {900, 300, 700, 1200, 500, 800, 650, 640};
  Timestamp last{};
  for (int i = 0; i < 8; ++i) {
    const Nanoseconds device{std::int64_t{20'000'000} * i};
    last = e.map(device, Timestamp{device + true_offset + Microseconds(delays_us[i])});
    if (i < 4) {
      EXPECT_EQ(e.offset(), true_offset + Microseconds(i == 0 ? 900 : 300)) << i;
    }
  }
  // Window of the last 4 delays {500, 800, 650, 640}: minimum 500 us.
  EXPECT_EQ(e.offset(), true_offset + Microseconds(500));
  EXPECT_EQ(last.time_since_epoch(), Nanoseconds{std::int64_t{20'000'000} * 7} + e.offset());
  e.reset();
  EXPECT_EQ(e.offset(), Nanoseconds{0});
}

}  // namespace evfuse
