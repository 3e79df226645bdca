#include "evfuse/core/thread_priority.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <thread>

namespace evfuse {
namespace {

int policy_of_this_thread() {
  int policy = -1;
  sched_param p{};
  pthread_getschedparam(pthread_self(), &policy, &p);
  return policy;
}

TEST(ScopedRealtime, PriorityZeroChangesNothing) {
  const int before = policy_of_this_thread();
  {
    const ScopedRealtime rt(0);
    EXPECT_FALSE(rt.active());
    EXPECT_TRUE(rt.error().empty());
    EXPECT_EQ(policy_of_this_thread(), before);
  }
  EXPECT_EQ(policy_of_this_thread(), before);
}

TEST(ScopedRealtime, FifoInScopeInheritedByNewThreadsRestoredAfter) {
  ASSERT_EQ(policy_of_this_thread(), SCHED_OTHER);
  {
    const ScopedRealtime rt(3);
    if (!rt.active()) {
      EXPECT_NE(rt.error().find("SCHED_FIFO priority 3"), std::string::npos) << rt.error();
      EXPECT_EQ(policy_of_this_thread(), SCHED_OTHER);
      GTEST_SKIP() << "SCHED_FIFO refused here (no CAP_SYS_NICE): " << rt.error();
    }
    EXPECT_EQ(policy_of_this_thread(), SCHED_FIFO);
    int inherited = -1, after_reset = -1;
    std::thread([&] {
      inherited = policy_of_this_thread();
      use_normal_scheduling();
      after_reset = policy_of_this_thread();
    }).join();
    EXPECT_EQ(inherited, SCHED_FIFO);
    EXPECT_EQ(after_reset, SCHED_OTHER);
  }
  EXPECT_EQ(policy_of_this_thread(), SCHED_OTHER);
}

TEST(ScopedRealtime, NormalSchedulingOnANormalThreadIsANoOp) {
  use_normal_scheduling();
  EXPECT_EQ(policy_of_this_thread(), SCHED_OTHER);
}

}  // namespace
}  // namespace evfuse
