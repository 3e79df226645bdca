// A real service under a fake systemd notify socket: READY and WATCHDOG arrive, health samples of
// a second process arrive over DDS, and SIGTERM stops it cleanly with exit 0 and STOPPING.
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>

#include <atomic>
#include <chrono>
#include <mutex>

#include "helpers.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;

// Reads datagrams on its own thread, as systemd does: a full queue would block sd_notify().
class NotifySocket {
 public:
  explicit NotifySocket(const std::filesystem::path& path) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof(addr.sun_path), "%s", path.c_str());
    bound_ = bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
    timeval tv{0, 50000};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
    reader_ = std::thread([this] {
      while (!done_) {
        char buf[512];
        const ssize_t n = recv(fd_, buf, sizeof(buf), 0);
        if (n <= 0) continue;
        std::lock_guard lock(mutex_);
        seen_ += std::string(buf, static_cast<std::size_t>(n)) + "\n";
      }
    });
  }
  ~NotifySocket() {
    done_ = true;
    reader_.join();
    close(fd_);
  }
  bool bound() const { return bound_; }
  /// @brief True once a datagram containing `needle` arrived (waits up to `timeout`).
  bool wait_for(const std::string& needle, milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    do {
      if (seen().find(needle) != std::string::npos) return true;
      std::this_thread::sleep_for(milliseconds(20));
    } while (std::chrono::steady_clock::now() < end);
    return false;
  }
  std::string seen() {
    std::lock_guard lock(mutex_);
    return seen_;
  }

 private:
  int fd_ = -1;
  bool bound_ = false;
  std::atomic<bool> done_{false};
  std::mutex mutex_;
  std::string seen_;
  std::thread reader_;
};

std::string config(const std::string& name, const std::filesystem::path& json_lines) {
  return "service:\n  name: " + name +
         "\n  log_level: info\n  health_rate_hz: 10\n"
         "dds:\n  domain_id: 0\n  profiles_file: " +
         kProfiles +
         "\n  participant_profile: evfuse_local\n"
         "monitor:\n  report_period_s: 0.5\n  stale_after_s: 1.0\n  json_lines_path: '" +
         json_lines.string() + "'\n";
}

TEST(ServiceLifecycle, NotifiesSystemdSharesHealthAndStopsOnSigterm) {
  TempDir dir;
  NotifySocket notify(dir.path / "notify.sock");
  ASSERT_TRUE(notify.bound());
  const auto name = "mon_" + std::to_string(getpid());
  const auto lines = dir.path / "health.jsonl";
  const auto cfg = dir.write("a.yaml", config(name, lines));
  auto monitor =
      start({service_binary("health_monitor"), "--config", cfg.string()},
            {{"NOTIFY_SOCKET", (dir.path / "notify.sock").string()}, {"WATCHDOG_USEC", "300000"}});
  EXPECT_TRUE(notify.wait_for("READY=1", milliseconds(10000))) << notify.seen();
  EXPECT_TRUE(notify.wait_for("WATCHDOG=1", milliseconds(3000))) << notify.seen();

  const auto peer_name = "peer_" + std::to_string(getpid());
  const auto peer_cfg = dir.write("b.yaml", config(peer_name, dir.path / "peer.jsonl"));
  auto peer =
      start({service_binary("health_monitor"), "--config", peer_cfg.string(), "--run-for", "2"});
  EXPECT_EQ(peer.wait(milliseconds(15000)), 0) << peer.err();

  monitor.signal(SIGTERM);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(monitor.wait(milliseconds(5000)), 0) << monitor.err();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, milliseconds(3000));
  EXPECT_TRUE(notify.wait_for("STOPPING=1", milliseconds(1000))) << notify.seen();

  const std::string log = read_text(lines);
  EXPECT_NE(log.find("\"service\":\"" + peer_name + "\""), std::string::npos) << log;
  EXPECT_NE(log.find("\"state\":\"running\""), std::string::npos);
  EXPECT_NE(log.find("\"state\":\"stopping\""), std::string::npos);  // the peer's last sample
  EXPECT_NE(monitor.err().find(peer_name), std::string::npos);       // status table
}

}  // namespace
}  // namespace evfuse::it
