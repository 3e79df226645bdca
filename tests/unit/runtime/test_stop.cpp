#include <signal.h>

#include <atomic>
#include <thread>
#include <vector>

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

bool wait_for_user_requests(const StopSignal& stop, std::uint64_t n) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (stop.user_requests() < n && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return stop.user_requests() == n;
}

TEST(StopSignal, Sigusr1CountsUserRequestsWithoutStopping) {
  StopSignal stop;
  EXPECT_EQ(stop.user_requests(), 0u);
  for (std::uint64_t i = 1; i <= 3; ++i) {
    ASSERT_EQ(kill(getpid(), SIGUSR1), 0);
    EXPECT_TRUE(wait_for_user_requests(stop, i)) << "after signal " << i;
  }
  EXPECT_FALSE(stop.wait_for(std::chrono::milliseconds(20)));
  EXPECT_FALSE(stop.requested());
  stop.request_user();
  EXPECT_EQ(stop.user_requests(), 4u);
  ASSERT_EQ(kill(getpid(), SIGTERM), 0);
  EXPECT_TRUE(stop.wait_for(std::chrono::seconds(2)));
  EXPECT_EQ(stop.signal_number(), SIGTERM);
  EXPECT_EQ(stop.user_requests(), 4u);
}

TEST(StopSignal, UserRequestsFromManyThreadsAreAllCounted) {
  StopSignal stop;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&stop] {
      for (int i = 0; i < 1000; ++i) stop.request_user();
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(stop.user_requests(), 4000u);
  EXPECT_FALSE(stop.requested());
}

TEST(StopSignal, ListenersAreWokenOnStopAndUserRequestsWhileTheyLive) {
  StopSignal stop;
  std::atomic<int> woken{0};
  {
    auto listener = stop.add_listener([&woken] { woken.fetch_add(1); });
    stop.request_user();
    EXPECT_EQ(woken.load(), 1);
    auto moved = std::move(listener);
    stop.request_user();
    EXPECT_EQ(woken.load(), 2);
  }
  stop.request_user();
  EXPECT_EQ(woken.load(), 2);  // unregistered with its (moved) listener
  auto again = stop.add_listener([&woken] { woken.fetch_add(10); });
  stop.request();
  EXPECT_EQ(woken.load(), 12);
}

}  // namespace
}  // namespace evfuse::service
