#include <signal.h>

#include <gtest/gtest.h>

#include "evfuse/service/stop.hpp"

namespace evfuse::service {
namespace {

TEST(StopSignal, SigtermRequestsStop) {
  StopSignal stop;
  EXPECT_FALSE(stop.wait_for(std::chrono::milliseconds(20)));
  ASSERT_EQ(kill(getpid(), SIGTERM), 0);
  EXPECT_TRUE(stop.wait_for(std::chrono::seconds(2)));
  EXPECT_EQ(stop.signal_number(), SIGTERM);
}

TEST(StopSignal, ManualRequest) {
  StopSignal stop;
  stop.request();
  EXPECT_TRUE(stop.requested());
  EXPECT_TRUE(stop.wait_for(std::chrono::seconds(0)));
  EXPECT_EQ(stop.signal_number(), 0);
}

}  // namespace
}  // namespace evfuse::service
