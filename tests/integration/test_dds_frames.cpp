// Two processes exchange 1920x1200x3 frames over zero-copy DDS; a subscriber is SIGKILLed
// mid-stream while the publisher keeps its rate; a killed publisher's segment is cleaned up.
#include <signal.h>

#include <iostream>

#include "helpers.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;

TEST(DdsFrames, FiveHundredFramesZeroCopyAllChecksumsCorrect) {
  const auto topic = unique("frames500");
  auto sub = start(worker("sub", topic, 500));
  std::this_thread::sleep_for(milliseconds(300));
  auto pub = start(worker("pub", topic, 500));
  ASSERT_EQ(pub.wait(milliseconds(60000)), 0) << pub.err();
  ASSERT_EQ(sub.wait(milliseconds(20000)), 0) << sub.err();
  const auto p = last_json(pub.out());
  const auto s = last_json(sub.out());
  EXPECT_EQ(p["published"], 500);
  EXPECT_EQ(p["loan_failures"], 0);
  EXPECT_EQ(s["received"], 500);
  EXPECT_EQ(s["checksum_ok"], 500);
  EXPECT_EQ(s["corrupted"], 0);
  EXPECT_EQ(s["overwritten"], 0);
  std::cout << "received " << s["received"] << ", checksum ok " << s["checksum_ok"]
            << ", median latency " << s["latency_median_ms"] << " ms" << std::endl;
}

TEST(DdsFrames, PublisherKeepsRateWhenSubscriberIsKilled) {
  const auto topic = unique("crash");
  const int frames = 450;  // 9 s at 50 Hz
  auto victim = start(worker("sub", topic, frames));
  std::this_thread::sleep_for(milliseconds(300));
  auto pub = start(worker("pub", topic, frames));
  std::this_thread::sleep_for(milliseconds(2500));
  victim.signal(SIGKILL);
  EXPECT_EQ(victim.wait(milliseconds(2000)), 128 + SIGKILL);
  std::this_thread::sleep_for(milliseconds(1500));
  auto late = start(worker("sub", topic, frames));
  ASSERT_EQ(pub.wait(milliseconds(60000)), 0) << pub.err();
  ASSERT_EQ(late.wait(milliseconds(20000)), 0) << late.err();
  const auto p = last_json(pub.out());
  const auto s = last_json(late.out());
  EXPECT_EQ(p["published"], frames);
  const auto per_second = p["per_second"].get<std::vector<int>>();
  ASSERT_GE(per_second.size(), 9u);
  std::cout << "publisher frames per second:";
  for (int n : per_second) std::cout << " " << n;
  std::cout << "; late subscriber received " << s["received"] << ", checksum ok "
            << s["checksum_ok"] << std::endl;
  for (std::size_t i = 0; i + 1 < per_second.size(); ++i) {  // last window is partial
    EXPECT_GE(per_second[i], 48) << "second " << i;
  }
  EXPECT_GE(s["received"].get<int>(), 100);
  EXPECT_EQ(s["checksum_ok"], s["received"]);
  EXPECT_EQ(s["corrupted"], 0);
}

std::vector<std::filesystem::path> segments_of(pid_t pid) {
  std::vector<std::filesystem::path> out;
  char tag[16];
  std::snprintf(tag, sizeof(tag), ".%02x.%02x.", pid & 0xFF, (pid >> 8) & 0xFF);
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm")) {
    const auto n = e.path().filename().string();
    if (n.rfind("fast_datasharing_", 0) == 0 && n.find(tag) == 28) out.push_back(e.path());
  }
  return out;
}

TEST(DdsFrames, StaleSegmentsOfKilledWriterAreCleanedAtStartup) {
  const auto topic = unique("stale");
  auto sub = start(worker("sub", topic, 300));
  std::this_thread::sleep_for(milliseconds(300));
  auto pub = start(worker("pub", topic, 300));
  std::vector<std::filesystem::path> segs;
  for (int i = 0; i < 100 && segs.empty(); ++i) {
    std::this_thread::sleep_for(milliseconds(50));
    segs = segments_of(pub.pid());
  }
  ASSERT_FALSE(segs.empty()) << "publisher created no data-sharing segment";
  pub.signal(SIGKILL);
  pub.wait(milliseconds(2000));
  sub.signal(SIGKILL);
  sub.wait(milliseconds(2000));
  for (const auto& s : segs) EXPECT_TRUE(std::filesystem::exists(s)) << s;
  // Any evfuse process cleans dead processes' segments when it starts.
  auto args = worker("sub", unique("stale2"), 1);
  args.insert(args.end(), {"--match-timeout", "0.2"});
  auto next = start(args);
  EXPECT_EQ(next.wait(milliseconds(10000)), 0);
  for (const auto& s : segs) EXPECT_FALSE(std::filesystem::exists(s)) << s;
}

}  // namespace
}  // namespace evfuse::it
