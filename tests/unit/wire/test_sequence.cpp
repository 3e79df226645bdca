// SequenceTracker: a reader's view of one writer's sequence numbers.

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "evfuse/wire/sequence.hpp"

namespace evfuse::wire {
namespace {

TEST(SequenceTracker, ConsecutiveNumbersAreNextSteps) {
  SequenceTracker t;
  EXPECT_EQ(t.process(0).step, SequenceStep::kFirst);
  for (std::uint64_t s = 1; s < 100; ++s) EXPECT_EQ(t.process(s).step, SequenceStep::kNext);
  EXPECT_EQ(t.received(), 100U);
  EXPECT_EQ(t.missing(), 0U);
  EXPECT_EQ(t.restarts(), 0U);
}

TEST(SequenceTracker, AGapCountsTheMissingSamples) {
  SequenceTracker t;
  t.process(3);
  const SequenceResult r = t.process(10);
  EXPECT_EQ(r.step, SequenceStep::kGap);
  EXPECT_EQ(r.missing, 6U);
  EXPECT_EQ(t.process(11).step, SequenceStep::kNext);
  EXPECT_EQ(t.missing(), 6U);
  EXPECT_EQ(t.gaps(), 1U);
}

// The bug this replaces: seq - next on unsigned numbers added ~1.8e19 drops on a restart.
TEST(SequenceTracker, AWriterRestartToZeroIsARestartNotAGap) {
  SequenceTracker t;
  for (std::uint64_t s = 0; s < 5000; ++s) t.process(s);
  const SequenceResult r = t.process(0);
  EXPECT_EQ(r.step, SequenceStep::kRestart);
  EXPECT_EQ(r.missing, 0U);
  EXPECT_EQ(t.process(1).step, SequenceStep::kNext);
  EXPECT_EQ(t.restarts(), 1U);
  EXPECT_EQ(t.missing(), 0U);
}

TEST(SequenceTracker, ARestartWhoseFirstSamplesWereMissedCountsThem) {
  SequenceTracker t;
  for (std::uint64_t s = 0; s < 5000; ++s) t.process(s);
  const SequenceResult r = t.process(3);  // 0, 1, 2 of the new stream never arrived
  EXPECT_EQ(r.step, SequenceStep::kRestart);
  EXPECT_EQ(r.missing, 3U);
  EXPECT_EQ(t.restarts(), 1U);
  EXPECT_EQ(t.missing(), 3U);
}

TEST(SequenceTracker, ADuplicateAndALateSampleAreNeitherGapsNorRestarts) {
  SequenceTracker t(16);
  for (std::uint64_t s = 0; s <= 100; ++s) t.process(s);
  EXPECT_EQ(t.process(100).step, SequenceStep::kDuplicate);
  EXPECT_EQ(t.process(90).step, SequenceStep::kLate);
  EXPECT_EQ(t.process(101).step, SequenceStep::kNext);    // the late one did not move the stream
  EXPECT_EQ(t.process(50).step, SequenceStep::kRestart);  // beyond the reorder window
  EXPECT_EQ(t.duplicates(), 1U);
  EXPECT_EQ(t.late(), 1U);
  EXPECT_EQ(t.restarts(), 1U);
  EXPECT_EQ(t.missing(), 50U);
}

TEST(SequenceTracker, WrapAroundAtTwoToTheSixtyFourIsANextStep) {
  SequenceTracker t;
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
  t.process(kMax - 1);
  EXPECT_EQ(t.process(kMax).step, SequenceStep::kNext);
  EXPECT_EQ(t.process(0).step, SequenceStep::kNext);
  EXPECT_EQ(t.process(1).step, SequenceStep::kNext);
  EXPECT_EQ(t.missing(), 0U);
  EXPECT_EQ(t.restarts(), 0U);
}

TEST(SequenceTracker, ResetStartsAFreshStreamButKeepsTotals) {
  SequenceTracker t;
  t.process(0);
  t.process(5);
  t.reset();
  EXPECT_EQ(t.process(100).step, SequenceStep::kFirst);
  EXPECT_EQ(t.missing(), 4U);
}

}  // namespace
}  // namespace evfuse::wire
