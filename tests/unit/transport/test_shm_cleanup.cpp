#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>

#include <gtest/gtest.h>

#include "evfuse/dds/shm_cleanup.hpp"

namespace evfuse::dds {
namespace {

const std::string kA = "010f78fd0c22a0710000aaaa";
const std::string kB = "010f78fd0c22a0710000bbbb";
const std::string kC = "010f78fd0c22a0710000cccc";

std::string segment_name(const std::string& hex, const char* entity = "0.0.1.3") {
  std::string dotted;
  for (std::size_t i = 0; i < 24; i += 2) dotted += (i ? "." : "") + hex.substr(i, 2);
  return "fast_datasharing_" + dotted + "_" + entity;
}

std::filesystem::path scratch(const char* tag) {
  const auto dir = std::filesystem::temp_directory_path() /
                   (std::string("evfuse-") + tag + "-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(ShmCleanup, ParsesGuidPrefixFromSegmentName) {
  EXPECT_EQ(
      datasharing_segment_prefix("fast_datasharing_01.0f.78.fd.0c.22.a0.71.00.00.00.00_0.0.1.3"),
      "010f78fd0c22a07100000000");
  EXPECT_EQ(datasharing_segment_prefix(segment_name(kA)), kA);
  EXPECT_EQ(datasharing_segment_prefix("fastrtps_port7400"), "");
  EXPECT_EQ(datasharing_segment_prefix("fast_datasharing_01.0f.zz"), "");
  EXPECT_EQ(datasharing_segment_prefix("fast_datasharing_01.0f.78.fd.0c.22.a0.71.00.00.00"), "");
}

// A: owner alive (lock held here); B: owner died (lock file, nobody holds it); C: no evfuse owner
// lock at all (another program, or a process of another PID namespace whose pid means nothing
// here) -- only B's segments and lock go.
TEST(ShmCleanup, RemovesOnlySegmentsOfDeadEvfuseOwners) {
  const auto dir = scratch("shm");
  auto a = OwnerLock::acquire(kA, dir);
  ASSERT_TRUE(a.ok()) << a.error().message;
  EXPECT_EQ(a->path(), dir / ("evfuse_owner_" + kA + ".lock"));
  EXPECT_FALSE(std::filesystem::exists(dir / ("evfuse_owner_" + kA + ".lock.new")));
  std::ofstream(dir / ("evfuse_owner_" + kB + ".lock")) << "";
  for (const auto& h : {kA, kB, kC}) {
    std::ofstream(dir / segment_name(h)) << "x";
    std::ofstream(dir / segment_name(h, "0.0.2.4")) << "x";
  }
  auto removed = clean_stale_datasharing_segments(dir);
  std::sort(removed.begin(), removed.end());
  const std::vector<std::string> expected{(dir / ("evfuse_owner_" + kB + ".lock")).string(),
                                          (dir / segment_name(kB)).string(),
                                          (dir / segment_name(kB, "0.0.2.4")).string()};
  EXPECT_EQ(removed, expected);
  for (const auto& h : {kA, kC}) EXPECT_TRUE(std::filesystem::exists(dir / segment_name(h)));
  { auto gone = std::move(a.value()); }
  EXPECT_FALSE(std::filesystem::exists(dir / ("evfuse_owner_" + kA + ".lock")));
  std::filesystem::remove_all(dir);
}

// The liveness check holds across PID namespaces: a lock held by a process in a namespace of
// its own (flock(1) under unshare) keeps its segments; once it exits they are stale.
TEST(ShmCleanup, OwnerInAnotherPidNamespaceKeepsItsSegments) {
  const auto dir = scratch("shmns");
  const auto lock = dir / ("evfuse_owner_" + kA + ".lock");
  std::ofstream(dir / segment_name(kA)) << "x";
  const std::string cmd = "unshare --pid --fork flock -n " + lock.string() + " sh -c 'touch " +
                          (dir / "held").string() + "; sleep 3' &";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  for (int i = 0; i < 100 && !std::filesystem::exists(dir / "held"); ++i) usleep(20000);
  if (!std::filesystem::exists(dir / "held")) {
    std::filesystem::remove_all(dir);
    GTEST_SKIP() << "cannot create a PID namespace here (unshare --pid needs root)";
  }
  EXPECT_TRUE(clean_stale_datasharing_segments(dir).empty());
  EXPECT_TRUE(std::filesystem::exists(dir / segment_name(kA)));
  for (int i = 0; i < 300 && !clean_stale_datasharing_segments(dir).size(); ++i) usleep(20000);
  EXPECT_FALSE(std::filesystem::exists(dir / segment_name(kA)));
  EXPECT_FALSE(std::filesystem::exists(lock));
  std::filesystem::remove_all(dir);
}

TEST(ShmCleanup, RestrictsOnlyFilesThisProcessHoldsAndOwns) {
  const auto dir = scratch("shmmode");
  for (const char* f : {"fastrtps_0123456789abcdef", "fast_datasharing_x", "unrelated", "idle_x"}) {
    std::ofstream(dir / f) << "x";
    std::filesystem::permissions(dir / f, std::filesystem::perms(0644));
  }
  std::filesystem::rename(dir / "idle_x", dir / "fastrtps_idle");
  std::vector<int> fds;
  for (const char* f : {"fastrtps_0123456789abcdef", "fast_datasharing_x", "unrelated"}) {
    fds.push_back(::open((dir / f).c_str(), O_RDONLY));
  }
  EXPECT_EQ(restrict_own_shared_memory(0660, dir), 2);
  auto mode = [&](const char* f) {
    return static_cast<int>(std::filesystem::status(dir / f).permissions());
  };
  EXPECT_EQ(mode("fastrtps_0123456789abcdef"), 0660);
  EXPECT_EQ(mode("fast_datasharing_x"), 0660);
  EXPECT_EQ(mode("unrelated"), 0644);
  EXPECT_EQ(mode("fastrtps_idle"), 0644);  // not held by this process
  EXPECT_EQ(restrict_own_shared_memory(0660, dir), 0);
  for (int fd : fds) ::close(fd);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace evfuse::dds

#include <fcntl.h>
#include <sys/file.h>

namespace evfuse::dds {
namespace {

TEST(ShmCleanup, ZombieTransportFilesGoLockedOnesStay) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("evfuse-shmt-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  for (const char* f :
       {"fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el", "fastrtps_fedcba9876543210",
        "fastrtps_fedcba9876543210_el", "fastrtps_port7411", "fastrtps_port7411_el",
        "sem.fastrtps_port7411_mutex", "fastrtps_port7400_sl", "unrelated_el"}) {
    std::ofstream(dir / f) << "x";
  }
  const int held = ::open((dir / "fastrtps_fedcba9876543210_el").c_str(), O_RDWR);
  ASSERT_EQ(::flock(held, LOCK_EX | LOCK_NB), 0);  // a live owner holds this segment

  const auto removed = clean_zombie_shm_transport_files(dir);
  EXPECT_EQ(removed.size(), 5u);
  EXPECT_FALSE(std::filesystem::exists(dir / "fastrtps_0123456789abcdef"));
  EXPECT_FALSE(std::filesystem::exists(dir / "fastrtps_port7411"));
  EXPECT_FALSE(std::filesystem::exists(dir / "sem.fastrtps_port7411_mutex"));
  EXPECT_TRUE(std::filesystem::exists(dir / "fastrtps_fedcba9876543210"));
  EXPECT_TRUE(std::filesystem::exists(dir / "fastrtps_fedcba9876543210_el"));
  EXPECT_TRUE(std::filesystem::exists(dir / "fastrtps_port7400_sl"));
  EXPECT_TRUE(std::filesystem::exists(dir / "unrelated_el"));
  ::close(held);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace evfuse::dds
