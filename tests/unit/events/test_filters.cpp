// Golden cases for the background-activity, refractory and ROI filters, and packet-split
// invariance of every filter.

#include <gtest/gtest.h>

#include "evfuse/events/anti_flicker_filter.hpp"
#include "evfuse/events/background_activity_filter.hpp"
#include "evfuse/events/filter.hpp"
#include "evfuse/events/refractory_filter.hpp"
#include "evfuse/events/roi_filter.hpp"
#include "evfuse/events/spatiotemporal_filter.hpp"
#include "synthetic.hpp"

namespace evfuse::events {
namespace {

using testing::ev;

static_assert(EventFilter<SpatiotemporalFilter>);
static_assert(EventFilter<BackgroundActivityFilter>);
static_assert(EventFilter<RefractoryFilter>);
static_assert(EventFilter<AntiFlickerFilter>);
static_assert(EventFilter<RoiFilter>);

template <class F>
std::vector<Event> run(const typename F::Params& p, const std::vector<Event>& in) {
  F f(p);
  std::vector<Event> out;
  f.process(in, out);
  return out;
}

TEST(BackgroundActivityFilter, Golden) {
  BackgroundActivityFilter::Params p;
  p.sensor = {10, 10};
  p.max_dt = Microseconds{100};
  const std::vector<Event> in{
      ev(0, 5, 5),     // 0: no history -> drop
      ev(50, 5, 5),    // 1: same pixel only -> drop (a pixel never supports itself)
      ev(100, 6, 6),   // 2: diagonal neighbour fired at 50 (dt 50) -> keep
      ev(200, 7, 6),   // 3: neighbour 6,6 at 100, dt == max_dt inclusive -> keep
      ev(301, 8, 6),   // 4: neighbour 7,6 at 200, dt 101 -> drop
      ev(301, 9, 6),   // 5: neighbour 8,6 at 301 (dropped events still support) -> keep
      ev(310, 7, 6),   // 6: 8,6 at 301 -> keep
      ev(320, 0, 0),   // 7: corner, nothing around -> drop
      ev(330, 1, 1),   // 8: corner 0,0 at 320 -> keep
      ev(340, 3, 1),   // 9: two pixels away from 1,1 -> drop
      ev(345, 10, 1),  // off-sensor: dropped, gives no support
      ev(350, 9, 1),   // 10: off-sensor 10,1 must not count -> drop
      ev(360, 9, 9),
      ev(360, 9, 8, Polarity::kOff),  // same timestamp as its neighbour, polarity ignored -> keep
  };
  const std::vector<Event> expected{in[2], in[3], in[5], in[6], in[8], in[13]};
  EXPECT_TRUE(run<BackgroundActivityFilter>(p, in) == expected);
}

TEST(RefractoryFilter, Golden) {
  RefractoryFilter::Params p;
  p.sensor = {4, 4};
  p.period = Microseconds{1000};
  const std::vector<Event> in{
      ev(0, 1, 1),    ev(500, 1, 1),  ev(999, 1, 1, Polarity::kOff),
      ev(1000, 1, 1), ev(1000, 2, 1), ev(1700, 1, 1),
      ev(1999, 1, 1), ev(2000, 1, 1), ev(2000, 4, 1),
      ev(2001, 2, 1),
  };
  // 1,1 keeps 0, 1000 (== period after 0), 2000; 2,1 keeps 1000 and 2001; off-sensor dropped.
  const std::vector<Event> expected{in[0], in[3], in[4], in[7], in[9]};
  EXPECT_TRUE(run<RefractoryFilter>(p, in) == expected);
}

TEST(RoiFilter, GoldenKeepAndDrop) {
  RoiFilter::Params p;
  p.sensor = {20, 10};
  p.rects = {{2, 2, 3, 2}, {4, 3, 10, 100}, {-5, -5, 6, 6}};  // overlapping, clipped
  const std::vector<Event> in{ev(0, 2, 2),  ev(1, 4, 3), ev(2, 5, 2), ev(3, 1, 3), ev(4, 13, 9),
                              ev(5, 14, 9), ev(6, 0, 0), ev(7, 1, 1), ev(8, 2, 1), ev(9, 25, 5)};
  // inside: 2,2 (r0) 4,3 (r0 and r1) 13,9 (r1) 0,0 (r2); outside: 5,2 1,3 14,9 1,1 2,1;
  // 25,5 is off-sensor and dropped in both modes.
  p.mode = RoiFilter::Mode::kKeepInside;
  EXPECT_TRUE(run<RoiFilter>(p, in) == (std::vector<Event>{in[0], in[1], in[4], in[6]}));
  p.mode = RoiFilter::Mode::kDropInside;
  EXPECT_TRUE(run<RoiFilter>(p, in) == (std::vector<Event>{in[2], in[3], in[5], in[7], in[8]}));
  RoiFilter f(p);
  EXPECT_FALSE(f.keeps(2, 2));
  EXPECT_TRUE(f.keeps(2, 1));
  EXPECT_FALSE(f.keeps(25, 5));
  p.rects.push_back({0, 0, 0, 5});
  ASSERT_EQ(p.validate().size(), 1U);
  EXPECT_EQ(p.validate()[0].key, "roi.rects[3].width");
}

TEST(Filters, ValidateRejectsBadTimes) {
  BackgroundActivityFilter::Params ba;
  ba.max_dt = Microseconds{0};
  ASSERT_EQ(ba.validate().size(), 1U);
  EXPECT_EQ(ba.validate()[0].key, "background_activity.max_dt_s");
  RefractoryFilter::Params rf;
  rf.sensor = {0, 10};
  rf.period = Microseconds{-1};
  ASSERT_EQ(rf.validate().size(), 2U);
  EXPECT_EQ(rf.validate()[0].key, "refractory.sensor.width");
  EXPECT_EQ(rf.validate()[1].key, "refractory.period_s");
  AntiFlickerFilter::Params af;
  af.mains_hz.clear();
  ASSERT_EQ(af.validate().size(), 1U);
  EXPECT_EQ(af.validate()[0].key, "anti_flicker.mains_hz");
  af.band_min_hz = 40;
  af.band_max_hz = 60;
  EXPECT_TRUE(af.validate().empty());
  af.merge_window = Microseconds{20'000};
  ASSERT_EQ(af.validate().size(), 1U);
  EXPECT_EQ(af.validate()[0].key, "anti_flicker.merge_window_s");
}

// Dense random data on a small sensor so every filter both keeps and drops.
std::vector<Event> split_data() {
  std::vector<Event> v = testing::random_events(40'000, 32, 24, 40, 99);
  v.push_back(ev(v.back().t.count(), 32, 0));
  return v;
}

TEST(Filters, PacketSplitInvariance) {
  const std::vector<Event> in = split_data();
  const SensorSize s{32, 24};
  {
    SpatiotemporalFilter::Params p;
    p.sensor = s;
    p.min_events = 8;
    testing::expect_split_invariant<SpatiotemporalFilter>(p, in);
  }
  {
    BackgroundActivityFilter::Params p;
    p.sensor = s;
    p.max_dt = Microseconds{300};
    testing::expect_split_invariant<BackgroundActivityFilter>(p, in);
  }
  {
    RefractoryFilter::Params p;
    p.sensor = s;
    p.period = Microseconds{5000};
    testing::expect_split_invariant<RefractoryFilter>(p, in);
  }
  {
    RoiFilter::Params p;
    p.sensor = s;
    p.rects = {{3, 3, 10, 10}};
    testing::expect_split_invariant<RoiFilter>(p, in);
  }
  {
    // Random data rarely looks like flicker: add a blinking block so both branches run.
    std::vector<Event> with_flicker = in;
    for (std::int64_t t = 0; t < in.back().t.count(); t += 10'000) {
      for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 4; ++x) {
          with_flicker.push_back(ev(t + 10 * x, x, y, Polarity::kOn));
          with_flicker.push_back(ev(t + 5000 + 10 * y, x, y, Polarity::kOff));
        }
      }
    }
    testing::sort_by_time(with_flicker);
    AntiFlickerFilter::Params p;
    p.sensor = s;
    testing::expect_split_invariant<AntiFlickerFilter>(p, with_flicker);
    p.block_size = 2;
    testing::expect_split_invariant<AntiFlickerFilter>(p, with_flicker);
  }
}

}  // namespace
}  // namespace evfuse::events
