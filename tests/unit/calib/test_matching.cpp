#include <gtest/gtest.h>

#include "evfuse/calib/matching.hpp"

namespace evfuse::calib {
namespace {

const Mat3 kTruth(2.5, 0, 200, 0, 2.5, -20, 0, 0, 1);

// Outline of a w x h box at (x0, y0), n points per side.
void box(std::vector<cv::Point2f>& out, float x0, float y0, float w, float h, int n) {
  for (int i = 0; i < n; ++i) {
    const float a = static_cast<float>(i) / static_cast<float>(n);
    out.emplace_back(x0 + a * w, y0);
    out.emplace_back(x0 + a * w, y0 + h);
    out.emplace_back(x0, y0 + a * h);
    out.emplace_back(x0 + w, y0 + a * h);
  }
}

std::vector<cv::Point2f> mapped(const std::vector<cv::Point2f>& p, const Mat3& t) {
  std::vector<cv::Point2f> out;
  out.reserve(p.size());
  for (const auto& q : p) out.emplace_back(geometry::apply(t, cv::Point2d(q)));
  return out;
}

TEST(ClusterMatcher, PairsThreeObjects) {
  std::vector<cv::Point2f> ev;
  box(ev, 50, 50, 40, 20, 20);    // cluster 0
  box(ev, 300, 200, 60, 30, 20);  // cluster 1
  box(ev, 500, 400, 30, 30, 20);  // cluster 2
  auto rgb = mapped(ev, kTruth);
  std::reverse(rgb.begin(), rgb.end());  // other cluster order in RGB
  ClusterMatcher::Params p;
  p.event = {20, 2};
  p.rgb = {50, 2};
  const Mat3 prior(2.5, 0, 160, 0, 2.5, 0, 0, 0, 1);
  const auto m = ClusterMatcher(p).process(ev, rgb, prior);
  EXPECT_EQ(m.event.count, 3);
  EXPECT_EQ(m.rgb.count, 3);
  ASSERT_EQ(m.pairs.size(), 3u);
  for (const auto& cp : m.pairs) {
    EXPECT_LT(cv::norm(geometry::apply(kTruth, cp.event_centroid) - cp.rgb_centroid), 3.0);
  }
  p.mode = MatchMode::kSingleObject;
  const auto s = ClusterMatcher(p).process(ev, rgb, prior);
  ASSERT_EQ(s.pairs.size(), 1u);
  EXPECT_EQ(s.pairs[0].event.size(), ev.size());
}

TEST(PairMatcher, CoarseScaleAndPointPairs) {
  std::vector<cv::Point2f> ev;
  box(ev, 100, 100, 40, 20, 25);
  const auto rgb = mapped(ev, kTruth);
  const PairMatcher pm({});
  std::vector<cv::Point2d> e(ev.begin(), ev.end()), r(rgb.begin(), rgb.end());
  const Mat3 c = pm.coarse(e, r);
  EXPECT_NEAR(c(0, 0), 2.5, 1e-6);
  EXPECT_NEAR(c(1, 1), 2.5, 1e-6);
  EXPECT_NEAR(c(0, 2), 200, 1e-4);
  ClusterPair cp;
  for (int i = 0; i < static_cast<int>(ev.size()); ++i) {
    cp.event.push_back(i);
    cp.rgb.push_back(i);
  }
  const auto pairs = pm.process(ev, rgb, cp, 7);
  ASSERT_GE(pairs.size(), 90u);
  for (const auto& p : pairs) {
    EXPECT_EQ(p.frame, 7);
    EXPECT_LT(transfer_error(kTruth, p), 1e-3);
  }
  // Below M assignments the cluster pair gives nothing.
  ClusterPair tiny;
  tiny.event = {0, 1, 2};
  tiny.rgb = {0, 1, 2};
  EXPECT_TRUE(pm.process(ev, rgb, tiny, 0).empty());
}

}  // namespace
}  // namespace evfuse::calib
