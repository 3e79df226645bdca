#include <unistd.h>

#include <fstream>

#include <gtest/gtest.h>

#include "evfuse/dds/shm_cleanup.hpp"

namespace evfuse::dds {
namespace {

std::string segment_name(long pid) {
  char buf[128];
  std::snprintf(buf, sizeof(buf),
                "fast_datasharing_01.0f.78.fd.%02lx.%02lx.a0.71.00.00.00.00_0.0.1.3", pid & 0xFF,
                (pid >> 8) & 0xFF);
  return buf;
}

TEST(ShmCleanup, ParsesPidFromGuidPrefix) {
  EXPECT_EQ(datasharing_segment_pid("fast_datasharing_01.0f.78.fd.0c.22.a0.71.00.00.00.00_0.0.1.3"),
            0x220c);
  EXPECT_EQ(datasharing_segment_pid("fastrtps_port7400"), -1);
  EXPECT_EQ(datasharing_segment_pid("fast_datasharing_01.0f.zz"), -1);
  EXPECT_EQ(datasharing_segment_pid("fast_datasharing_01.0f.78.fd.0c.22.a0.71.00.00.00"), -1);
}

TEST(ShmCleanup, RemovesOnlySegmentsOfDeadProcesses) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("evfuse-shm-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  // A pid that cannot be running: find a low-16 value with no live process.
  long dead = -1;
  for (long cand = 0xFFFE; cand > 0x8000; --cand) {
    bool used = false;
    for (const auto& e : std::filesystem::directory_iterator("/proc")) {
      const std::string n = e.path().filename().string();
      if (!n.empty() && std::isdigit(static_cast<unsigned char>(n[0])) &&
          (std::stol(n) & 0xFFFF) == cand) {
        used = true;
        break;
      }
    }
    if (!used) {
      dead = cand;
      break;
    }
  }
  ASSERT_GT(dead, 0);
  const auto alive_file = dir / segment_name(getpid());
  const auto dead_file = dir / segment_name(dead);
  const auto other_file = dir / "fastrtps_port7400";
  for (const auto& f : {alive_file, dead_file, other_file}) std::ofstream(f) << "x";

  const auto removed = clean_stale_datasharing_segments(dir);
  ASSERT_EQ(removed.size(), 1u);
  EXPECT_EQ(removed[0], dead_file.string());
  EXPECT_TRUE(std::filesystem::exists(alive_file));
  EXPECT_TRUE(std::filesystem::exists(other_file));
  EXPECT_FALSE(std::filesystem::exists(dead_file));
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
