// The multi-host profile: clients of a Fast DDS discovery server (on 127.0.0.1:11811, as in
// deploy/dds/evfuse_profiles.xml) find each other through it, and not without it.
#include <signal.h>

#include "helpers.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;

std::string config(const std::string& name, const std::filesystem::path& lines) {
  return "service:\n  name: " + name +
         "\n  log_level: warn\n  health_rate_hz: 10\n"
         "dds:\n  domain_id: 0\n  profiles_file: " +
         kProfiles +
         "\n  participant_profile: evfuse_discovery_client\n"
         "monitor:\n  report_period_s: 1.0\n  stale_after_s: 2.0\n  json_lines_path: '" +
         lines.string() + "'\n";
}

/// @brief Runs a monitor and a peer as discovery clients; returns the peer samples seen.
std::size_t peer_samples_seen(const TempDir& dir) {
  const auto peer = "peer_" + std::to_string(getpid());
  const auto lines = dir.path / "mon.jsonl";
  std::filesystem::remove(lines);
  auto mon = start({service_binary("health_monitor"), "--config",
                    dir.write("mon.yaml", config("mon", lines)).string(), "--run-for", "4"});
  std::this_thread::sleep_for(milliseconds(500));
  auto p = start({service_binary("health_monitor"), "--config",
                  dir.write("peer.yaml", config(peer, dir.path / "p.jsonl")).string(), "--run-for",
                  "2.5"});
  EXPECT_EQ(p.wait(milliseconds(15000)), 0) << p.err();
  EXPECT_EQ(mon.wait(milliseconds(15000)), 0) << mon.err();
  const std::string log = read_text(lines);
  std::size_t n = 0;
  for (auto pos = log.find(peer); pos != std::string::npos; pos = log.find(peer, pos + 1)) ++n;
  return n;
}

TEST(DiscoveryServer, ClientsDiscoverEachOtherThroughTheServer) {
  if (!std::filesystem::exists("/usr/bin/fast-discovery-server")) {
    GTEST_SKIP() << "/usr/bin/fast-discovery-server missing (package fastdds-tools)";
  }
  TempDir dir;
  EXPECT_EQ(peer_samples_seen(dir), 0u) << "clients must not discover each other without a server";
  auto server =
      start({"/usr/bin/fast-discovery-server", "-i", "0", "-l", "127.0.0.1", "-p", "11811"});
  std::this_thread::sleep_for(milliseconds(500));
  ASSERT_TRUE(server.running()) << server.err() << server.out();
  EXPECT_GE(peer_samples_seen(dir), 10u);
  server.signal(SIGINT);
  server.wait(milliseconds(5000));
}

}  // namespace
}  // namespace evfuse::it
