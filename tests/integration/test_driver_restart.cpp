// event_driver killed and restarted (as systemd would) while event_frames and calibration
// consume its packets: both report one sequence restart on evfuse/health and in their report,
// not ~1.8e19 drops (the unsigned seq - next underflow this guards against), and event_frames
// restarts its filters and frames with the new sensor timeline within a second, without growing.
#include <signal.h>

#include <algorithm>
#include <fstream>
#include <optional>

#include "evfuse/dds/datasharing_failure.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/wire/event_packet.hpp"
#include "evfuse/wire/health.hpp"
#include "evfuse/wire/image.hpp"
#include "evfuse/wire/topics.hpp"
#include "helpers.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;
const std::string kRecording = EVFUSE_SHARED_DATA_DIR "/events/gen3_640x480.evt2.raw";

struct RestartSetup {
  TempDir dir;
  std::string events = unique("events"), triggers = unique("triggers"), rgb = unique("rgb");
  std::string frame = unique("frame");
  std::string frames_name = "it-frames-" + std::to_string(getpid());
  std::string calib_name = "it-calib-" + std::to_string(getpid());
  std::filesystem::path driver_cfg, frames_cfg, calib_cfg, report = dir.path / "frames.json";

  RestartSetup() {
    std::string d = read_text(kConfigDir + "/event_driver.yaml");
    d = replace_once(d, "../dds/evfuse_profiles.xml", kProfiles);
    d = replace_once(d, "../../../shared/data/events/gen3_640x480.evt2.raw", kRecording);
    d = replace_once(d, "evfuse/events/packets", events);
    d = replace_once(d, "evfuse/events/triggers", triggers);
    d = replace_once(d, "loop: false", "loop: true");
    d = replace_once(d, "wait_for_subscribers_s: 5.0", "wait_for_subscribers_s: 10");
    driver_cfg = dir.write("event_driver.yaml", d);
    std::string f = read_text(kConfigDir + "/event_frames.yaml");
    f = replace_once(f, "../dds/evfuse_profiles.xml", kProfiles);
    f = replace_once(f, "name: event_frames", "name: " + frames_name);
    f = replace_once(f, "health_rate_hz: 1.0", "health_rate_hz: 4.0");
    f = replace_once(f, "evfuse/events/packets", events);
    f = replace_once(f, "calibration_topic: evfuse/calibration/extrinsic",
                     "calibration_topic: \"\"");
    f = replace_once(f, "evfuse/events/frame", frame);
    f = replace_once(f, "report_path: \"\"", "report_path: \"" + report.string() + "\"");
    frames_cfg = dir.write("event_frames.yaml", f);
    std::string c = read_text(kConfigDir + "/calibration.yaml");
    c = replace_once(c, "../dds/evfuse_profiles.xml", kProfiles);
    c = replace_once(c, "name: calibration ", "name: " + calib_name + " ");
    c = replace_once(c, "health_rate_hz: 1.0", "health_rate_hz: 4.0");
    c = replace_once(c, "config: calibration_algorithm.yaml",
                     "config: " + kConfigDir + "/calibration_algorithm.yaml");
    c = replace_once(c, "rgb_topic: evfuse/rgb/image", "rgb_topic: " + rgb);
    c = replace_once(c, "events_topic: evfuse/events/packets", "events_topic: " + events);
    c = replace_once(c, "topic: evfuse/calibration/extrinsic", "topic: " + unique("extrinsic"));
    calib_cfg = dir.write("calibration.yaml", c);
  }
};

/// Everything the test watches: both consumers' health, the packet sequence and the frames.
class Watch {
 public:
  explicit Watch(const RestartSetup& s) : s_(s) {
    auto part = dds::Participant::create({0, kProfiles, "evfuse_local", "it-watch"});
    EXPECT_TRUE(part.ok()) << part.error().message;
    auto h = dds::Subscriber<wire::HealthTopic>::create(*part, "evfuse/health", "health_reader");
    auto p =
        dds::Subscriber<wire::EventPacketTopic>::create(*part, s.events, "events_monitor_reader");
    auto f = dds::Subscriber<wire::ImageTopic>::create(*part, s.frame, "sensor_monitor_reader");
    EXPECT_TRUE(h.ok() && p.ok() && f.ok());
    health_.emplace(std::move(h.value()));
    packets_.emplace(std::move(p.value()));
    frames_.emplace(std::move(f.value()));
  }

  /// Polls until `done()` or `limit`.
  template <class Pred>
  void until(Pred done, milliseconds limit) {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end && !done()) {
      poll();
      std::this_thread::sleep_for(milliseconds(5));
    }
  }

  std::optional<wire::HealthReport> frames_health, calib_health;
  std::optional<std::chrono::steady_clock::time_point> new_packet_at, new_frame_at;
  std::uint64_t frames = 0;

 private:
  void poll() {
    auto hb = health_->take(16);
    for (std::size_t i = 0; i < hb->size(); ++i) {
      wire::HealthReport r = wire::from_msg((*hb)[i]);
      if (r.service == s_.frames_name) frames_health = r;
      if (r.service == s_.calib_name) calib_health = r;
    }
    auto pb = packets_->take(64);
    for (std::size_t i = 0; i < pb->size(); ++i) {
      const std::uint64_t seq = wire::from_msg((*pb)[i].header()).seq;
      if (last_seq_ && seq < *last_seq_ && !new_packet_at) new_packet_at = now();
      last_seq_ = seq;
    }
    auto fb = frames_->take(8);
    for (std::size_t i = 0; i < fb->size(); ++i) {
      const Microseconds t = wire::meta_of((*fb)[i]).sensor_t;
      if (last_frame_t_ && t < *last_frame_t_ && !new_frame_at) new_frame_at = now();
      last_frame_t_ = t;
      ++frames;
    }
  }
  static std::chrono::steady_clock::time_point now() { return std::chrono::steady_clock::now(); }

  const RestartSetup& s_;
  std::optional<dds::Subscriber<wire::HealthTopic>> health_;
  std::optional<dds::Subscriber<wire::EventPacketTopic>> packets_;
  std::optional<dds::Subscriber<wire::ImageTopic>> frames_;
  std::optional<std::uint64_t> last_seq_;
  std::optional<Microseconds> last_frame_t_;
};

bool has(const wire::HealthReport& r, const std::string& what) {
  return r.detail.find(what) != std::string::npos;
}

/// One kill-and-restart run; false when a consumer lost its data-sharing reader to the killed
/// writer (exit 75, see evfuse/dds/datasharing_failure.hpp) and the run says nothing.
bool restart_run() {
  RestartSetup s;
  Watch w(s);
  auto ef = start({service_binary("event_frames"), "--config", s.frames_cfg.string()});
  auto cal = start({service_binary("calibration"), "--config", s.calib_cfg.string()});
  auto first = start({service_binary("event_driver"), "--config", s.driver_cfg.string()});
  w.until([&] { return w.frames > 100 && w.calib_health && w.calib_health->processed > 0; },
          milliseconds(20000));
  EXPECT_GT(w.frames, 100U) << ef.err();
  if (w.frames <= 100) return true;
  const double rss_before = rss_mb(ef.pid());
  first.signal(SIGKILL);
  first.wait(milliseconds(5000));
  auto second = start({service_binary("event_driver"), "--config", s.driver_cfg.string()});
  const auto restarted = [](const std::optional<wire::HealthReport>& r) {
    return r && has(*r, "restarts=1");
  };
  const auto lost = [&] {
    return ef.wait(milliseconds(0)) == dds::kExitDataSharingLost ||
           cal.wait(milliseconds(0)) == dds::kExitDataSharingLost;
  };
  w.until(
      [&] {
        return lost() ||
               (w.new_frame_at && restarted(w.frames_health) && restarted(w.calib_health));
      },
      milliseconds(20000));
  // 8 s more of the new stream. Until the killed writer's lease ends (6 s) its data-sharing pool
  // stays mapped beside the new writer's, so the RSS peaks by about the pages read of one pool.
  double rss_peak = 0;
  for (int i = 0; i < 16 && !lost(); ++i) {
    w.until([] { return false; }, milliseconds(500));
    rss_peak = std::max(rss_peak, rss_mb(ef.pid()));
  }
  if (lost()) {
    std::cout << "a consumer lost its data-sharing reader to the killed driver (exit 75):\n"
              << ef.err() << cal.err() << std::endl;
    return false;
  }
  const double rss_after = rss_mb(ef.pid());
  EXPECT_TRUE(w.frames_health && w.calib_health);
  if (!w.frames_health || !w.calib_health) return true;
  EXPECT_TRUE(w.new_packet_at.has_value()) << "the second driver published nothing";
  EXPECT_TRUE(w.new_frame_at.has_value()) << "no frame of the new timeline";
  if (!w.new_packet_at || !w.new_frame_at) return true;
  const double resume_s = std::chrono::duration<double>(*w.new_frame_at - *w.new_packet_at).count();
  std::cout << "first frame of the new timeline " << resume_s * 1000 << " ms after its first packet"
            << "; event_frames RSS " << rss_before << " MB -> " << rss_after << " MB (peak "
            << rss_peak << " MB)"
            << "\nevent_frames: drops " << w.frames_health->drops << ", " << w.frames_health->detail
            << "\ncalibration: drops " << w.calib_health->drops << ", " << w.calib_health->detail
            << "\n";
  EXPECT_LT(resume_s, 1.0);
  EXPECT_LT(rss_after - rss_before, 10.0);
  EXPECT_LT(rss_peak - rss_before, 40.0);
  EXPECT_TRUE(restarted(w.frames_health)) << w.frames_health->detail;
  EXPECT_TRUE(restarted(w.calib_health)) << w.calib_health->detail;
  EXPECT_TRUE(has(*w.frames_health, "timeline_restarts=1")) << w.frames_health->detail;
  // A new stream's first packets may be missed while the reader matches the new writer: a few,
  // never ~1.8e19.
  EXPECT_LT(w.frames_health->drops, 10'000U);
  EXPECT_LT(w.calib_health->drops, 10'000U);
  second.signal(SIGTERM);
  EXPECT_EQ(second.wait(milliseconds(10000)), 0) << second.err();
  ef.signal(SIGTERM);
  EXPECT_EQ(ef.wait(milliseconds(10000)), 0) << ef.err();
  cal.signal(SIGTERM);
  EXPECT_EQ(cal.wait(milliseconds(10000)), 0) << cal.err();
  const auto report = nlohmann::json::parse(read_text(s.report));
  EXPECT_EQ(report["sequence_restarts"], 1);
  EXPECT_EQ(report["timeline_restarts"], 1);
  EXPECT_LT(report["sequence_gaps"].get<std::uint64_t>(), 10'000U);
  return true;
}

// A SIGKILL can land while the driver holds a reader's data-sharing notification mutex; that
// reader's process then exits 75 (by design, for systemd to restart it). Such a run is repeated:
// up to 3 runs, at least one must reach the checks.
TEST(DriverRestart, ConsumersReportARestartAndFramesResumeWithinASecond) {
  if (!std::filesystem::exists(kRecording)) GTEST_SKIP() << "missing test data: " << kRecording;
  bool checked = false;
  for (int run = 0; run < 3 && !checked; ++run) checked = restart_run();
  EXPECT_TRUE(checked) << "every run lost a consumer's data-sharing reader";
}

}  // namespace
}  // namespace evfuse::it
