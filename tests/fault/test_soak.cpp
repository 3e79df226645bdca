// Soak: every service of the pipeline at full rate, as separate processes over DDS —
// event_driver (real recording, looped, 10.6 Mev/s) -> event_frames and calibration,
// rgb_capture (vtest.avi looped at 50 fps) -> motion and calibration, health_monitor over all.
// After a warm-up, the RSS of every process is sampled every 10 s: growth from the first sample
// to the last stays <= 5 MB per process, every process stays alive, and every service reports
// progress on evfuse/health in every 10 s interval (0 stalls).
// EVFUSE_SOAK_S sets the measured duration (default 60 s; the README's figures: 600).
#include <signal.h>

#include <cstdlib>
#include <iomanip>
#include <map>
#include <optional>

#include "evfuse/dds/subscriber.hpp"
#include "evfuse/wire/health.hpp"
#include "evfuse/wire/topics.hpp"
#include "pipeline_setup.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

TEST(Soak, EveryServiceRunsWithoutGrowthOrStalls) {
  if (!std::filesystem::exists(kFaultRecording)) GTEST_SKIP() << "missing: " << kFaultRecording;
  if (!std::filesystem::exists(kFaultVideo)) GTEST_SKIP() << kFaultVideo << " missing: opencv-doc";
  const char* env = std::getenv("EVFUSE_SOAK_S");
  const int soak_s = env != nullptr ? std::atoi(env) : 60;
  ASSERT_GE(soak_s, 10) << "EVFUSE_SOAK_S must be at least 10";
  MatrixSetup setup;
  const std::vector<Service> services = {setup.health_monitor(), setup.event_frames(),
                                         setup.calibration(),    setup.motion(),
                                         setup.rgb_capture(),    setup.event_driver()};
  auto part = dds::Participant::create({0, kProfiles, "evfuse_local", "soak-observer"});
  ASSERT_TRUE(part.ok());
  auto health = dds::Subscriber<wire::HealthTopic>::create(*part, "evfuse/health", "health_reader");
  ASSERT_TRUE(health.ok());
  std::map<std::string, std::uint64_t> processed;
  const auto poll_for = [&](Clock::duration d) {
    const auto end = Clock::now() + d;
    while (Clock::now() < end) {
      auto b = health->take(64);
      for (std::size_t i = 0; i < b->size(); ++i) {
        const wire::HealthReport r = wire::from_msg((*b)[i]);
        processed[r.service] = std::max(processed[r.service], r.processed);
      }
      std::this_thread::sleep_for(milliseconds(20));
    }
  };
  std::vector<Subprocess> procs;
  for (const auto& s : services) procs.push_back(start({s.binary, "--config", s.config.string()}));
  poll_for(std::chrono::seconds(20));  // warm-up: discovery, calibration window, OpenCV buffers
  std::vector<std::vector<double>> rss(services.size());
  int stalls = 0;
  const int samples = soak_s / 10 + 1;
  for (int k = 0; k < samples; ++k) {
    if (k > 0) {
      const auto before = processed;
      poll_for(std::chrono::seconds(10));
      for (const auto& s : services) {
        if (processed[s.name] <= before.at(s.name)) {
          ++stalls;
          ADD_FAILURE() << s.name << " made no progress in interval " << k;
        }
      }
    }
    for (std::size_t i = 0; i < services.size(); ++i) {
      ASSERT_TRUE(procs[i].running()) << services[i].name << " died\n" << procs[i].err();
      rss[i].push_back(rss_mb(procs[i].pid()));
    }
    for (const auto& s : services) ASSERT_TRUE(processed.count(s.name)) << s.name << " silent";
  }
  std::cout << "soak " << soak_s << " s, RSS MB first -> last (growth):\n";
  for (std::size_t i = 0; i < services.size(); ++i) {
    const double growth = rss[i].back() - rss[i].front();
    std::cout << "  " << std::left << std::setw(16)
              << services[i].binary.substr(services[i].binary.rfind('/') + 8) << std::fixed
              << std::setprecision(1) << rss[i].front() << " -> " << rss[i].back() << " ("
              << std::showpos << growth << std::noshowpos << "), processed "
              << processed[services[i].name] << "\n";
    EXPECT_LE(growth, 5.0) << services[i].name;
  }
  std::cout << "stalls " << stalls << std::endl;
  EXPECT_EQ(stalls, 0);
  for (std::size_t i = procs.size(); i-- > 0;) {
    procs[i].signal(SIGTERM);
    EXPECT_EQ(procs[i].wait(milliseconds(15000)), 0) << services[i].name << "\n" << procs[i].err();
  }
}

}  // namespace
}  // namespace evfuse::it
