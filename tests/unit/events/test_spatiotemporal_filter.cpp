#include "evfuse/events/spatiotemporal_filter.hpp"

#include <cstdlib>
#include <tuple>

#include <gtest/gtest.h>

#include "synthetic.hpp"

namespace evfuse::events {
namespace {

using testing::ev;

// Literal transcription of the documented definition.
std::vector<Event> brute_force(const SpatiotemporalFilter::Params& p,
                               const std::vector<Event>& in) {
  std::vector<Event> out;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Event& e = in[i];
    if (e.x >= p.sensor.width || e.y >= p.sensor.height) continue;
    int n = 0;
    for (std::size_t j = 0; j <= i; ++j) {
      const Event& o = in[j];
      if (o.x >= p.sensor.width || o.y >= p.sensor.height) continue;
      if (std::abs(int{o.x} - int{e.x}) <= p.radius_x &&
          std::abs(int{o.y} - int{e.y}) <= p.radius_y && o.t >= e.t - p.window && o.t <= e.t) {
        ++n;
      }
    }
    if (n >= p.min_events) out.push_back(e);
  }
  return out;
}

class SpatiotemporalBruteForce
    : public ::testing::TestWithParam<std::tuple<int, int, int, int, int>> {};

TEST_P(SpatiotemporalBruteForce, MatchesDefinitionOnRandomData) {
  const auto [rx, ry, window_us, min_events, max_step] = GetParam();
  SpatiotemporalFilter::Params p;
  p.sensor = {40, 30};
  p.radius_x = rx;
  p.radius_y = ry;
  p.window = Microseconds{window_us};
  p.min_events = min_events;
  ASSERT_TRUE(p.validate().empty());
  std::vector<Event> in =
      testing::random_events(6000, 40, 30, max_step, 7U + static_cast<unsigned>(rx));
  in.push_back(ev(in.back().t.count(), 40, 3));  // off-sensor: ignored, never counted
  in.push_back(ev(in.back().t.count(), 3, 30));
  const std::vector<Event> expected = brute_force(p, in);
  // Non-trivial: some but not all survive.
  ASSERT_GT(expected.size(), in.size() / 20);
  ASSERT_LT(expected.size(), in.size() * 19 / 20);
  SpatiotemporalFilter f(p);
  std::vector<Event> got;
  EXPECT_EQ(f.process(in, got), expected.size());
  EXPECT_TRUE(got == expected);
  testing::expect_split_invariant<SpatiotemporalFilter>(p, in);
}

INSTANTIATE_TEST_SUITE_P(
    Params, SpatiotemporalBruteForce,
    ::testing::Values(std::make_tuple(1, 1, 2000, 3, 3),     // 3x3
                      std::make_tuple(2, 2, 3000, 12, 2),    // 5x5, many ties
                      std::make_tuple(3, 1, 1500, 6, 1),     // anisotropic, dense ties
                      std::make_tuple(0, 0, 20000, 3, 4),    // single pixel
                      std::make_tuple(2, 3, 500, 100, 0),    // all timestamps equal
                      std::make_tuple(4, 4, 4000, 30, 1)));  // E = 30 as in the paper

TEST(SpatiotemporalFilter, EventCountsItselfAndBoundsAreInclusive) {
  SpatiotemporalFilter::Params p;
  p.sensor = {10, 10};
  p.radius_x = 1;
  p.radius_y = 1;
  p.window = Microseconds{100};
  p.min_events = 2;
  SpatiotemporalFilter f(p);
  std::vector<Event> out;
  f.process(std::vector<Event>{ev(0, 5, 5)}, out);  // alone: count 1 < 2
  EXPECT_TRUE(out.empty());
  f.process(std::vector<Event>{ev(100, 6, 6)}, out);  // t - window == 0: inclusive -> 2
  ASSERT_EQ(out.size(), 1U);
  f.process(std::vector<Event>{ev(201, 4, 4)}, out);  // 6,6 is at 100 < 201-100: only 1
  EXPECT_EQ(out.size(), 1U);
  f.process(std::vector<Event>{ev(201, 8, 8)}, out);  // 2 px from 6,6 and 4 from 4,4
  EXPECT_EQ(out.size(), 1U);
  f.process(std::vector<Event>{ev(201, 4, 4)}, out);  // same pixel, same time: counts
  EXPECT_EQ(out.size(), 2U);
  p.min_events = 1;
  SpatiotemporalFilter all(p);
  std::vector<Event> kept;
  all.process(std::vector<Event>{ev(0, 0, 0), ev(5, 9, 9)}, kept);
  EXPECT_EQ(kept.size(), 2U);
}

TEST(SpatiotemporalFilter, ValidateNamesKeys) {
  SpatiotemporalFilter::Params p;
  p.radius_x = -1;
  p.window = Microseconds{0};
  p.min_events = 0;
  const config::Issues issues = p.validate();
  ASSERT_EQ(issues.size(), 3U);
  EXPECT_EQ(issues[0].key, "spatiotemporal.radius_x");
  EXPECT_EQ(issues[1].key, "spatiotemporal.window_s");
  EXPECT_EQ(issues[2].key, "spatiotemporal.min_events");
  EXPECT_THROW(SpatiotemporalFilter{p}, std::invalid_argument);
}

}  // namespace
}  // namespace evfuse::events
