#include <signal.h>

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "evfuse/core/subprocess.hpp"
#include "evfuse/dds/datasharing_failure.hpp"

namespace evfuse::dds {
namespace {

using std::chrono::milliseconds;

// The child run (this binary with EVFUSE_DSF_CHILD=<what>) installs the handler and lets an
// exception with that message escape a thread, as Fast DDS 2.9.1's DataSharingListener does.
void child_if_asked() {
  const char* what = std::getenv("EVFUSE_DSF_CHILD");
  if (what == nullptr) return;
  install_datasharing_failure_handler("unit-child");
  std::thread([m = std::string(what)] { throw std::runtime_error(m); }).join();
  std::_Exit(0);
}

Subprocess run_child(const std::string& what) {
  auto p = Subprocess::start({self_executable(), "--gtest_filter=DataSharingFailure.*"},
                             {{"EVFUSE_DSF_CHILD", what}});
  EXPECT_TRUE(p.ok());
  return std::move(p.value());
}

TEST(DataSharingFailure, LockTimeoutInAThreadExits75WithOneLine) {
  child_if_asked();
  auto p = run_child(
      "Interprocess mutex timeout when locking. Possible deadlock: owner died without unlocking?");
  EXPECT_EQ(p.wait(milliseconds(20000)), kExitDataSharingLost) << p.err();
  EXPECT_NE(p.err().find("unit-child [critical] Fast DDS data-sharing lock timed out"),
            std::string::npos)
      << p.err();
}

TEST(DataSharingFailure, OtherUncaughtExceptionsStillAbort) {
  child_if_asked();
  auto p = run_child("something else");
  EXPECT_EQ(p.wait(milliseconds(20000)), 128 + SIGABRT) << p.err();
  EXPECT_EQ(p.err().find("[critical]"), std::string::npos) << p.err();
}

TEST(DataSharingFailure, RecognisesOnlyTheLockTimeoutMessage) {
  EXPECT_TRUE(is_interprocess_lock_timeout(
      "Interprocess mutex timeout when locking. Possible deadlock: owner died without unlocking?"));
  EXPECT_FALSE(is_interprocess_lock_timeout("boost::interprocess_exception"));
  EXPECT_FALSE(is_interprocess_lock_timeout(""));
}

}  // namespace
}  // namespace evfuse::dds
