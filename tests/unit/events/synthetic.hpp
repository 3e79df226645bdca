#pragma once
// Test helpers: random and structured event streams, split-invariance check.

#include <algorithm>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include <gtest/gtest.h>

#include "evfuse/core/event.hpp"

namespace evfuse::events::testing {

inline Event ev(std::int64_t t_us, int x, int y, Polarity p = Polarity::kOn) {
  return Event{Microseconds{t_us}, static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), p};
}

// n events on a w x h sensor, time steps 0..max_step us (so many equal timestamps).
inline std::vector<Event> random_events(std::size_t n, int w, int h, int max_step,
                                        std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> dx(0, w - 1), dy(0, h - 1), ds(0, max_step), dp(0, 1);
  std::vector<Event> v;
  v.reserve(n);
  std::int64_t t = 1000;
  for (std::size_t i = 0; i < n; ++i) {
    t += ds(rng);
    v.push_back(ev(t, dx(rng), dy(rng), dp(rng) ? Polarity::kOn : Polarity::kOff));
  }
  return v;
}

// Stable sort by time (generators emit per source, then merge).
inline void sort_by_time(std::vector<Event>& v) {
  std::stable_sort(v.begin(), v.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
}

// Random packet boundaries, including empty and single-event packets.
inline std::vector<std::span<const Event>> random_split(std::span<const Event> all,
                                                        std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> kind(0, 9);
  std::vector<std::span<const Event>> parts;
  std::size_t i = 0;
  while (i < all.size()) {
    std::size_t n = 0;
    switch (kind(rng)) {
      case 0:
        n = 0;
        break;
      case 1:
        n = 1;
        break;
      case 2:
        n = 2;
        break;
      default:
        n = std::uniform_int_distribution<std::size_t>(1, 5000)(rng);
        break;
    }
    n = std::min(n, all.size() - i);
    parts.push_back(all.subspan(i, n));
    i += n;
  }
  return parts;
}

// Whole stream in one call vs. several random packetisations: identical outputs.
template <class Filter>
void expect_split_invariant(const typename Filter::Params& params, const std::vector<Event>& in) {
  Filter whole(params);
  std::vector<Event> expected;
  whole.process(in, expected);
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    Filter split(params);
    std::vector<Event> got;
    std::size_t appended = 0;
    for (std::span<const Event> part : random_split(in, seed)) appended += split.process(part, got);
    EXPECT_EQ(appended, got.size());
    ASSERT_EQ(got.size(), expected.size()) << "seed " << seed;
    EXPECT_TRUE(got == expected) << "seed " << seed;
  }
  // reset() returns to the initial state.
  whole.reset();
  std::vector<Event> again;
  whole.process(in, again);
  EXPECT_TRUE(again == expected);
}

}  // namespace evfuse::events::testing
