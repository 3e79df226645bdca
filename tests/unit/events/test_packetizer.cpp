#include <gtest/gtest.h>

#include "evfuse/events/packetizer.hpp"

namespace evfuse::events {
namespace {

Event ev(std::int64_t t, std::uint16_t x = 0) { return {Microseconds(t), x, 0, Polarity::kOn}; }

struct Got {
  std::int64_t b, e;
  std::vector<std::int64_t> ts;
  friend bool operator==(const Got&, const Got&) = default;
};

std::vector<Got> run(Packetizer& p, const std::vector<std::vector<Event>>& chunks, bool flush) {
  std::vector<Got> out;
  auto emit = [&](const Slice& s) {
    Got g{s.t_begin.count(), s.t_end.count(), {}};
    for (const auto& e : s.events) g.ts.push_back(e.t.count());
    out.push_back(g);
  };
  for (const auto& c : chunks) p.push(c, emit);
  if (flush) p.flush(emit);
  return out;
}

TEST(Packetizer, FixedSlicesFromFirstEventIncludingEmptyOnes) {
  Packetizer p({Microseconds(1000), 65536});
  const auto got = run(p, {{ev(100), ev(600), ev(1099)}, {ev(1100), ev(3500)}}, true);
  const std::vector<Got> want = {
      {100, 1100, {100, 600, 1099}}, {1100, 2100, {1100}}, {2100, 3100, {}}, {3100, 4100, {3500}}};
  EXPECT_EQ(got, want);
}

TEST(Packetizer, SliceCompleteOnlyWhenLaterEventSeen) {
  Packetizer p({Microseconds(1000), 65536});
  EXPECT_TRUE(run(p, {{ev(0), ev(999)}}, false).empty());
  EXPECT_EQ(run(p, {{ev(1000)}}, false).size(), 1u);
}

TEST(Packetizer, OverfullSliceIsSplitKeepingEveryEvent) {
  Packetizer p({Microseconds(1000), 2});
  const auto got = run(p, {{ev(0), ev(10), ev(20), ev(30), ev(40)}}, true);
  const std::vector<Got> want = {{0, 11, {0, 10}}, {11, 31, {20, 30}}, {31, 1000, {40}}};
  EXPECT_EQ(got, want);
}

TEST(Packetizer, ChunkBoundariesDoNotMatter) {
  std::vector<Event> all;
  for (int i = 0; i < 500; ++i) all.push_back(ev(i * 37 + (i % 7)));
  Packetizer whole({Microseconds(250), 16});
  const auto a = run(whole, {all}, true);
  Packetizer parts({Microseconds(250), 16});
  std::vector<std::vector<Event>> chunks;
  for (std::size_t i = 0; i < all.size(); i += 13) {
    chunks.emplace_back(all.begin() + static_cast<std::ptrdiff_t>(i),
                        all.begin() + static_cast<std::ptrdiff_t>(std::min(i + 13, all.size())));
  }
  EXPECT_EQ(run(parts, chunks, true), a);
  std::size_t n = 0;
  for (const auto& g : a) n += g.ts.size();
  EXPECT_EQ(n, all.size());
}

TEST(Packetizer, InvalidParamsRejected) {
  EXPECT_THROW(Packetizer({Microseconds(0), 10}), std::invalid_argument);
  EXPECT_THROW(Packetizer({Microseconds(1000), 70000}), std::invalid_argument);
}

}  // namespace
}  // namespace evfuse::events

#include "evfuse/events/accumulator.hpp"

namespace evfuse::events {
namespace {

TEST(Accumulator, PrefaultChangesNoOutput) {
  Accumulator::Params p;
  p.sensor = {64, 48};
  p.period = Microseconds(1000);
  std::vector<Event> ev;
  for (int i = 0; i < 5000; ++i) {
    ev.push_back({Microseconds(i), static_cast<std::uint16_t>(i % 64),
                  static_cast<std::uint16_t>(i % 48), i % 3 ? Polarity::kOn : Polarity::kOff});
  }
  Accumulator plain(p), warm(p);
  warm.prefault(100000);
  std::vector<Frame> a, b;
  plain.push(ev, a);
  warm.push(ev, b);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].t, b[i].t);
    EXPECT_EQ(cv::countNonZero(a[i].image != b[i].image), 0);
  }
}

}  // namespace
}  // namespace evfuse::events
