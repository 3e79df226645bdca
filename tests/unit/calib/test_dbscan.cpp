#include <random>

#include <gtest/gtest.h>

#include "evfuse/calib/dbscan.hpp"

namespace evfuse::calib {
namespace {

TEST(Dbscan, MatchesBruteForceReference) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<cv::Point2f> pts;
    std::normal_distribution<float> g(0, 8);
    std::uniform_real_distribution<float> u(0, 600);
    for (int c = 0; c < 5; ++c) {
      const cv::Point2f centre(u(rng), u(rng));
      for (int i = 0; i < 40; ++i) pts.push_back(centre + cv::Point2f(g(rng), g(rng)));
    }
    for (int i = 0; i < 60; ++i) pts.emplace_back(u(rng), u(rng));
    const Dbscan::Params p{10.0 + trial, 2 + trial % 4};
    const Clustering fast = Dbscan(p).process(pts);
    const Clustering ref = dbscan_reference(pts, p);
    EXPECT_EQ(fast.count, ref.count);
    EXPECT_EQ(fast.labels, ref.labels);
  }
}

TEST(Dbscan, KnownClustersAndNoise) {
  // Two lines of points 1 px apart, 100 px apart, and an isolated point.
  std::vector<cv::Point2f> pts;
  pts.reserve(16);
  for (int i = 0; i < 10; ++i) pts.emplace_back(static_cast<float>(i), 0.f);
  for (int i = 0; i < 5; ++i) pts.emplace_back(100.f + static_cast<float>(i), 0.f);
  pts.emplace_back(50.f, 50.f);
  const Clustering c = Dbscan({1.0, 2}).process(pts);
  ASSERT_EQ(c.count, 2);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(c.labels[static_cast<std::size_t>(i)], 0);
  for (int i = 10; i < 15; ++i) EXPECT_EQ(c.labels[static_cast<std::size_t>(i)], 1);
  EXPECT_EQ(c.labels[15], kNoise);
  // eps is inclusive: at 0.99 px nothing is a neighbour.
  EXPECT_EQ(Dbscan({0.99, 2}).process(pts).count, 0);
  EXPECT_THROW(Dbscan({0.0, 2}), std::invalid_argument);
}

}  // namespace
}  // namespace evfuse::calib
