#include <gtest/gtest.h>

#include "evfuse/events/time_guard.hpp"

namespace evfuse::events {
namespace {

Event ev(std::int64_t t) { return {Microseconds(t), 1, 2, Polarity::kOn}; }

std::vector<std::int64_t> run(TimeGuard& g, const std::vector<std::int64_t>& ts) {
  std::vector<Event> in, out;
  for (auto t : ts) in.push_back(ev(t));
  g.process(in, out);
  std::vector<std::int64_t> r;
  for (const auto& e : out) r.push_back(e.t.count());
  return r;
}

// clamp_back 100 us, max_jump 1000 us, confirm 300 us.
TimeGuard::Params params() { return {Microseconds(100), Microseconds(1000), Microseconds(300)}; }

TEST(TimeGuard, OrderedStreamPassesUnchanged) {
  TimeGuard g(params());
  EXPECT_EQ(run(g, {10, 20, 20, 500, 1400}), (std::vector<std::int64_t>{10, 20, 20, 500, 1400}));
  EXPECT_EQ(g.dropped(), 0u);
}

TEST(TimeGuard, SmallBackwardStepsAreClamped) {
  TimeGuard g(params());
  EXPECT_EQ(run(g, {1000, 950, 1010}), (std::vector<std::int64_t>{1000, 1000, 1010}));
  EXPECT_EQ(g.stats().clamped, 1u);
}

TEST(TimeGuard, ShortJumpFromACorruptTimeWordIsRejectedEitherWay) {
  TimeGuard g(params());
  EXPECT_EQ(run(g, {100, 200, 900000, 900050, 300, 400, 5, 8, 500}),
            (std::vector<std::int64_t>{100, 200, 300, 400, 500}));
  EXPECT_EQ(g.stats().rejected, 4u);
  EXPECT_EQ(g.stats().gaps + g.stats().restarts, 0u);
}

TEST(TimeGuard, RealForwardGapIsKeptOnceItSpansConfirm) {
  TimeGuard g(params());
  EXPECT_EQ(run(g, {100, 200}), (std::vector<std::int64_t>{100, 200}));
  EXPECT_TRUE(run(g, {50000, 50100}).empty());  // held across calls
  EXPECT_EQ(run(g, {50300, 50310}), (std::vector<std::int64_t>{50000, 50100, 50300, 50310}));
  EXPECT_EQ(g.stats().gaps, 1u);
  EXPECT_EQ(g.dropped(), 0u);
}

TEST(TimeGuard, PersistentBackwardRestartIsShiftedToStayOrdered) {
  TimeGuard g(params());
  run(g, {100000, 100010});
  // The sensor restarts at t = 0 and stays there: rebased to just after 100010.
  EXPECT_EQ(run(g, {0, 100, 300, 310}),
            (std::vector<std::int64_t>{100011, 100111, 100311, 100321}));
  EXPECT_EQ(run(g, {400}), (std::vector<std::int64_t>{100411}));
  EXPECT_EQ(g.stats().restarts, 1u);
  EXPECT_EQ(g.offset(), Microseconds(100011));
}

TEST(TimeGuard, InconsistentHeldRunIsDiscarded) {
  TimeGuard g(params());
  run(g, {100});
  EXPECT_TRUE(run(g, {90000, 5000000}).empty());
  EXPECT_EQ(g.stats().rejected, 1u);
  EXPECT_EQ(run(g, {200}), (std::vector<std::int64_t>{200}));
  EXPECT_EQ(g.stats().rejected, 2u);
}

}  // namespace
}  // namespace evfuse::events
