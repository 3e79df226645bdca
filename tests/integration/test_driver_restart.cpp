// event_driver killed and restarted (as systemd would) while event_frames and calibration
// consume its packets: both report one sequence restart on evfuse/health and in their report,
// not ~1.8e19 drops (the unsigned seq - next underflow this guards against).
#include <signal.h>

#include <optional>

#include "evfuse/dds/subscriber.hpp"
#include "evfuse/wire/health.hpp"
#include "evfuse/wire/topics.hpp"
#include "helpers.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;
const std::string kRecording = EVFUSE_SHARED_DATA_DIR "/events/gen3_640x480.evt2.raw";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << "config text changed: '" << from << "' not found";
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

struct RestartSetup {
  TempDir dir;
  std::string events = unique("events"), triggers = unique("triggers"), rgb = unique("rgb");
  std::string frames_name = "it-frames-" + std::to_string(getpid());
  std::string calib_name = "it-calib-" + std::to_string(getpid());
  std::filesystem::path driver_cfg, frames_cfg, calib_cfg, report = dir.path / "frames.json";

  RestartSetup() {
    std::string d = read_text(kConfigDir + "/event_driver.yaml");
    d = replace(d, "../dds/evfuse_profiles.xml", kProfiles);
    d = replace(d, "../../../shared/data/events/gen3_640x480.evt2.raw", kRecording);
    d = replace(d, "evfuse/events/packets", events);
    d = replace(d, "evfuse/events/triggers", triggers);
    d = replace(d, "loop: false", "loop: true");
    d = replace(d, "wait_for_subscribers_s: 5.0", "wait_for_subscribers_s: 10");
    driver_cfg = dir.write("event_driver.yaml", d);
    std::string f = read_text(kConfigDir + "/event_frames.yaml");
    f = replace(f, "../dds/evfuse_profiles.xml", kProfiles);
    f = replace(f, "name: event_frames", "name: " + frames_name);
    f = replace(f, "health_rate_hz: 1.0", "health_rate_hz: 4.0");
    f = replace(f, "evfuse/events/packets", events);
    f = replace(f, "calibration_topic: evfuse/calibration/extrinsic", "calibration_topic: \"\"");
    f = replace(f, "evfuse/events/frame", unique("frame"));
    f = replace(f, "report_path: \"\"", "report_path: \"" + report.string() + "\"");
    frames_cfg = dir.write("event_frames.yaml", f);
    std::string c = read_text(kConfigDir + "/calibration.yaml");
    c = replace(c, "../dds/evfuse_profiles.xml", kProfiles);
    c = replace(c, "name: calibration ", "name: " + calib_name + " ");
    c = replace(c, "health_rate_hz: 1.0", "health_rate_hz: 4.0");
    c = replace(c, "config: calibration_algorithm.yaml",
                "config: " + kConfigDir + "/calibration_algorithm.yaml");
    c = replace(c, "rgb_topic: evfuse/rgb/image", "rgb_topic: " + rgb);
    c = replace(c, "events_topic: evfuse/events/packets", "events_topic: " + events);
    c = replace(c, "topic: evfuse/calibration/extrinsic", "topic: " + unique("extrinsic"));
    calib_cfg = dir.write("calibration.yaml", c);
  }
};

struct Seen {
  std::optional<wire::HealthReport> frames, calib;
};

/// Health samples of both services until both satisfy `done` or `limit` passes.
template <class Pred>
Seen watch(dds::Subscriber<wire::HealthTopic>& sub, const RestartSetup& s, Pred done,
           milliseconds limit) {
  Seen seen;
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (sub.wait(milliseconds(100))) {
      auto b = sub.take(16);
      for (std::size_t i = 0; i < b->size(); ++i) {
        wire::HealthReport r = wire::from_msg((*b)[i]);
        if (r.service == s.frames_name) seen.frames = r;
        if (r.service == s.calib_name) seen.calib = r;
      }
    }
    if (seen.frames && seen.calib && done(*seen.frames) && done(*seen.calib)) break;
  }
  return seen;
}

bool has(const wire::HealthReport& r, const std::string& what) {
  return r.detail.find(what) != std::string::npos;
}

TEST(DriverRestart, ConsumersReportARestartNotAnUnderflow) {
  if (!std::filesystem::exists(kRecording)) GTEST_SKIP() << "missing test data: " << kRecording;
  RestartSetup s;
  auto part = dds::Participant::create({0, kProfiles, "evfuse_local", "it-health"});
  ASSERT_TRUE(part.ok()) << part.error().message;
  auto health = dds::Subscriber<wire::HealthTopic>::create(*part, "evfuse/health", "health_reader");
  ASSERT_TRUE(health.ok()) << health.error().message;
  auto ef = start({service_binary("event_frames"), "--config", s.frames_cfg.string()});
  auto cal = start({service_binary("calibration"), "--config", s.calib_cfg.string()});
  auto first = start({service_binary("event_driver"), "--config", s.driver_cfg.string()});
  const auto flowing = [](const wire::HealthReport& r) { return r.processed > 0; };
  const Seen before = watch(*health, s, flowing, milliseconds(20000));
  ASSERT_TRUE(before.frames && before.calib) << "no health from the consumers";
  ASSERT_GT(before.frames->processed, 0U) << ef.err();
  std::this_thread::sleep_for(milliseconds(1500));
  first.signal(SIGKILL);
  first.wait(milliseconds(5000));
  auto second = start({service_binary("event_driver"), "--config", s.driver_cfg.string()});
  const auto restarted = [](const wire::HealthReport& r) { return has(r, "restarts=1"); };
  const Seen after = watch(*health, s, restarted, milliseconds(20000));
  ASSERT_TRUE(after.frames && after.calib);
  std::cout << "event_frames: drops " << after.frames->drops << ", " << after.frames->detail
            << "\ncalibration: drops " << after.calib->drops << ", " << after.calib->detail << "\n";
  EXPECT_TRUE(restarted(*after.frames)) << after.frames->detail;
  EXPECT_TRUE(restarted(*after.calib)) << after.calib->detail;
  // A new stream's first packets may be missed while the reader matches the new writer: a few,
  // never ~1.8e19.
  EXPECT_LT(after.frames->drops, 10'000U);
  EXPECT_LT(after.calib->drops, 10'000U);
  second.signal(SIGTERM);
  EXPECT_EQ(second.wait(milliseconds(10000)), 0) << second.err();
  ef.signal(SIGTERM);
  EXPECT_EQ(ef.wait(milliseconds(10000)), 0) << ef.err();
  cal.signal(SIGTERM);
  EXPECT_EQ(cal.wait(milliseconds(10000)), 0) << cal.err();
  const auto report = nlohmann::json::parse(read_text(s.report));
  EXPECT_EQ(report["sequence_restarts"], 1);
  EXPECT_LT(report["sequence_gaps"].get<std::uint64_t>(), 10'000U);
}

}  // namespace
}  // namespace evfuse::it
