#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <iostream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "evfuse/core/subprocess.hpp"

namespace evfuse {
namespace {

using std::chrono::milliseconds;

bool alive(pid_t pid) { return ::kill(pid, 0) == 0 || errno != ESRCH; }

TEST(Subprocess, CapturesOutputAndExitCode) {
  auto p = Subprocess::start({"/bin/sh", "-c", "echo out; echo err >&2; exit 3"});
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->wait(milliseconds(10000)), 3);
  EXPECT_EQ(p->out(), "out\n");
  EXPECT_EQ(p->err(), "err\n");
}

TEST(Subprocess, PassesExtraEnvironment) {
  auto p = Subprocess::start({"/bin/sh", "-c", "printf %s \"$EVFUSE_X\""}, {{"EVFUSE_X", "42"}});
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->wait(milliseconds(10000)), 0);
  EXPECT_EQ(p->out(), "42");
}

TEST(Subprocess, MissingProgramIsAnError) {
  auto p = Subprocess::start({"/nonexistent/evfuse-nothing"});
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("/nonexistent/evfuse-nothing"), std::string::npos);
}

TEST(Subprocess, KilledSignalIsReportedAs128PlusSignal) {
  auto p = Subprocess::start({"/bin/sleep", "30"});
  ASSERT_TRUE(p.ok());
  p->signal(SIGKILL);
  EXPECT_EQ(p->wait(milliseconds(10000)), 128 + SIGKILL);
}

// The helper run (this binary with EVFUSE_SUBPROCESS_ORPHAN=1) starts a long child, prints its
// pid and aborts: the child must not outlive it.
TEST(Subprocess, ChildDiesWithACrashedParent) {
  if (std::getenv("EVFUSE_SUBPROCESS_ORPHAN") != nullptr) {
    auto child = Subprocess::start({"/bin/sleep", "60"});
    if (!child.ok()) std::_Exit(2);
    std::cout << "child " << child->pid() << std::endl;
    std::abort();
  }
  auto helper = Subprocess::start(
      {self_executable(), "--gtest_filter=Subprocess.ChildDiesWithACrashedParent"},
      {{"EVFUSE_SUBPROCESS_ORPHAN", "1"}});
  ASSERT_TRUE(helper.ok());
  ASSERT_EQ(helper->wait(milliseconds(20000)), 128 + SIGABRT) << helper->err();
  const std::string out = helper->out();
  const auto at = out.find("child ");
  ASSERT_NE(at, std::string::npos) << out;
  const pid_t child = static_cast<pid_t>(std::stol(out.substr(at + 6)));
  for (int i = 0; i < 400 && alive(child); ++i) std::this_thread::sleep_for(milliseconds(5));
  EXPECT_FALSE(alive(child)) << "orphan " << child << " survived its crashed parent";
}

}  // namespace
}  // namespace evfuse
