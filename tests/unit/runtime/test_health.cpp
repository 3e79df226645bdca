#include <gtest/gtest.h>

#include "evfuse/service/health.hpp"

namespace evfuse::service {
namespace {

TEST(HealthCounters, RateAndLatencyPerWindow) {
  HealthCounters c;
  c.add_processed(100);
  for (int i = 1; i <= 100; ++i) c.record_latency(std::chrono::milliseconds(i));
  const HealthSnapshot s = c.snapshot(std::chrono::seconds(2));
  EXPECT_DOUBLE_EQ(s.rate_hz, 50.0);
  EXPECT_DOUBLE_EQ(s.latency_p50_ms, 51.0);  // nearest rank of 100 samples at q=0.5
  EXPECT_DOUBLE_EQ(s.latency_p99_ms, 99.0);
  EXPECT_EQ(s.processed, 100u);
  EXPECT_FALSE(s.degraded);

  c.add_processed(10);
  c.add_drops(1);
  const HealthSnapshot t = c.snapshot(std::chrono::seconds(1));
  EXPECT_DOUBLE_EQ(t.rate_hz, 10.0);
  EXPECT_DOUBLE_EQ(t.latency_p50_ms, 0.0);  // window cleared
  EXPECT_EQ(t.drops, 1u);
  EXPECT_TRUE(t.degraded);
  EXPECT_FALSE(c.snapshot(std::chrono::seconds(1)).degraded);
}

TEST(HealthCounters, OverwrittenMarksDegraded) {
  HealthCounters c;
  c.set_overwritten(3);
  EXPECT_TRUE(c.snapshot(std::chrono::seconds(1)).degraded);
}

}  // namespace
}  // namespace evfuse::service

namespace evfuse::service {

TEST(HealthCounters, DetailAndImpairedReachTheSnapshot) {
  HealthCounters c;
  c.set_detail("camera=lost reconnects=0");
  c.set_impaired(true);
  const HealthSnapshot s = c.snapshot(std::chrono::seconds(1));
  EXPECT_EQ(s.detail, "camera=lost reconnects=0");
  EXPECT_TRUE(s.degraded);
  c.set_impaired(false);
  EXPECT_FALSE(c.snapshot(std::chrono::seconds(1)).degraded);
}

}  // namespace evfuse::service
