// The calibration service over real DDS: a simulated day recording (evfuse simulate, known
// transform) replayed by evfuse-rgb_capture and evfuse-event_driver; evfuse-calibration (mode
// once) publishes an ExtrinsicCalibration close to the ground truth, a late-joining reader still
// gets it (transient local), and the service reports the alignment baseline on evfuse/health.
#include <signal.h>

#include <optional>

#include <yaml-cpp/yaml.h>

#include "evfuse/dds/subscriber.hpp"
#include "evfuse/msg/ExtrinsicPubSubTypes.h"
#include "evfuse/msg/HealthPubSubTypes.h"
#include "helpers.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;
using CalibSub = dds::Subscriber<msg::ExtrinsicCalibrationPubSubType>;

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

/// Mean distance (RGB px) between the images of a 32 x 32 grid of event pixels under a and b.
double mean_grid_distance(const std::array<double, 9>& a, const std::vector<double>& b, int w,
                          int h) {
  auto map = [](const auto& m, double x, double y, double& u, double& v) {
    const double z = m[6] * x + m[7] * y + m[8];
    u = (m[0] * x + m[1] * y + m[2]) / z;
    v = (m[3] * x + m[4] * y + m[5]) / z;
  };
  double sum = 0;
  for (int j = 0; j < 32; ++j) {
    for (int i = 0; i < 32; ++i) {
      const double x = (w - 1) * i / 31.0, y = (h - 1) * j / 31.0;
      double ua = 0, va = 0, ub = 0, vb = 0;
      map(a, x, y, ua, va);
      map(b, x, y, ub, vb);
      sum += std::hypot(ua - ub, va - vb);
    }
  }
  return sum / 1024;
}

struct ServiceSetup {
  TempDir dir;
  std::string rgb_topic = unique("rgb"), events_topic = unique("events");
  std::string triggers_topic = unique("triggers"), calib_topic = unique("extrinsic");
  std::string name = "calibration-it-" + std::to_string(getpid());
  std::filesystem::path sim, rgb_cfg, driver_cfg, calib_cfg;

  // Both replays share a start (recording time 0 at start_at on the common clock), so RGB stamps
  // and event stamps describe the same recording time; a quarter of real time keeps the service
  // fed without loss on two shared cores.
  std::string start_at;
  ServiceSetup() {
    sim = dir.path / "sim";
    calib_cfg = dir.write("calibration_service.yaml", calibration_config());
  }

  /// Writes the two replay configs with a shared start `lead_ms` from now.
  void write_replay_configs(std::uint64_t lead_ms) {
    const std::uint64_t ms = to_wire_ns(CommonClock::now()) / 1'000'000 + lead_ms;
    start_at = std::to_string(ms / 1000) + "." + std::to_string(1000 + ms % 1000).substr(1);
    rgb_cfg = dir.write("rgb_capture.yaml", rgb_config());
    driver_cfg = dir.write("event_driver.yaml", driver_config());
  }

  std::string rgb_config() const {
    std::string s = replace(read_text(kConfigDir + "/rgb_capture.yaml"),
                            "../dds/evfuse_profiles.xml", kProfiles);
    s = replace(s, "source: aravis", "source: files");
    s = replace(s, "path: \"\"", "path: " + (sim / "rgb").string());
    s = replace(s, "timestamps_csv: \"\"",
                "timestamps_csv: " + (sim / "rgb_timestamps.csv").string());
    s = replace(s, "speed: 1.0", "speed: 0.25");
    s = replace(s, "wait_for_subscribers_s: 0 ", "wait_for_subscribers_s: 30 ");
    s = replace(s, "start_at_unix_s: 0 ", "start_at_unix_s: " + start_at + " ");
    return replace(s, "topic: evfuse/rgb/image", "topic: " + rgb_topic);
  }

  std::string driver_config() const {
    std::string s = replace(read_text(kConfigDir + "/event_driver.yaml"),
                            "../dds/evfuse_profiles.xml", kProfiles);
    s = replace(s, "../../../shared/data/events/gen3_640x480.evt2.raw",
                (sim / "events.raw").string());
    s = replace(s, "speed: 1.0", "speed: 0.25");
    s = replace(s, "evfuse/events/packets", events_topic);
    s = replace(s, "evfuse/events/triggers", triggers_topic);
    s = replace(s, "wait_for_subscribers_s: 5.0", "wait_for_subscribers_s: 30");
    s = replace(s, "start_at_unix_s: 0 ", "start_at_unix_s: " + start_at + " ");
    return replace(s, "match_settle_s: 0.5", "match_settle_s: 0");
  }

  std::string calibration_config() const {
    std::string s = read_text(kConfigDir + "/calibration_service.yaml");
    s = replace(s, "../dds/evfuse_profiles.xml", kProfiles);
    s = replace(s, "name: calibration ", "name: " + name + " ");
    s = replace(s, "config: calibration.yaml", "config: " + kConfigDir + "/calibration.yaml");
    s = replace(s, "rgb_topic: evfuse/rgb/image", "rgb_topic: " + rgb_topic);
    s = replace(s, "events_topic: evfuse/events/packets", "events_topic: " + events_topic);
    s = replace(s, "period_s: 2.0", "period_s: 1.0");
    s = replace(s, "window_s: 4.0", "window_s: 2.9");  // the whole 3 s recording
    s = replace(s, "max_fps: 12.5", "max_fps: 25");
    return replace(s, "topic: evfuse/calibration/extrinsic", "topic: " + calib_topic);
  }
};

std::optional<msg::ExtrinsicCalibration> wait_for_calibration(CalibSub& sub, milliseconds limit,
                                                              Subprocess* service) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (sub.wait(milliseconds(100))) {
      auto b = sub.take(1);
      if (!b->empty()) return (*b)[0];
    }
    if (service != nullptr && !service->running()) break;
  }
  return std::nullopt;
}

std::string wait_for_detail(dds::Subscriber<msg::ServiceHealthPubSubType>& health,
                            const std::string& name, const std::string& what, milliseconds limit) {
  std::string last;
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (!health.wait(milliseconds(100))) continue;
    auto b = health.take(16);
    for (std::size_t i = 0; i < b->size(); ++i) {
      if ((*b)[i].service() != name) continue;
      last = (*b)[i].detail();
      if (last.find(what) != std::string::npos) return last;
    }
  }
  return last;
}

TEST(CalibrationService, PublishesTheSimulatedTransformToLateJoinersToo) {
  ServiceSetup s;
  auto sim = start({kEvfuse, "simulate", "--out", s.sim.string(), "--seconds", "3", "--seed", "1",
                    "--scene", "day", "--rgb-size", "960x600", "--rgb-fps", "25", "--quiet"});
  ASSERT_EQ(sim.wait(milliseconds(60000)), 0) << sim.err();
  const auto gt = YAML::LoadFile((s.sim / "calibration_gt.yaml").string());
  const auto gt_transform = gt["transform"].as<std::vector<double>>();
  ASSERT_EQ(gt_transform.size(), 9u);

  auto part = dds::Participant::create({0, kProfiles, "evfuse_local", "it-calibration"});
  ASSERT_TRUE(part.ok()) << part.error().message;
  auto calib = CalibSub::create(*part, s.calib_topic, "calibration_reader");
  auto health = dds::Subscriber<msg::ServiceHealthPubSubType>::create(*part, "evfuse/health",
                                                                      "health_reader");
  ASSERT_TRUE(calib.ok() && health.ok());

  // The replays wait for their first subscriber: the calibration service, started last, so both
  // start at (nearly) the same moment.
  s.write_replay_configs(6000);
  auto rgb = start({service_binary("rgb_capture"), "--config", s.rgb_cfg.string()});
  auto driver = start({service_binary("event_driver"), "--config", s.driver_cfg.string()});
  std::this_thread::sleep_for(milliseconds(1500));
  auto service = start({service_binary("calibration"), "--config", s.calib_cfg.string()});

  const auto m = wait_for_calibration(*calib, milliseconds(80000), &service);
  ASSERT_TRUE(m.has_value()) << "no calibration arrived\n" << service.err();
  EXPECT_TRUE(m->status() == EVFUSE_CALIB_STATUS_REFINED ||
              m->status() == EVFUSE_CALIB_STATUS_COARSE);
  EXPECT_EQ(m->event_width(), 640u);
  EXPECT_EQ(m->event_height(), 480u);
  EXPECT_EQ(m->rgb_width(), 960u);
  EXPECT_EQ(m->rgb_height(), 600u);
  EXPECT_GT(m->inliers(), 100u);
  EXPECT_LE(m->reprojection_error_px(), 4.0);
  const double error = mean_grid_distance(m->transform(), gt_transform, 640, 480);
  std::cout << "calibration vs ground truth: mean grid distance " << error << " RGB px, status "
            << m->status() << ", reprojection error " << m->reprojection_error_px() << " px\n";
  EXPECT_LT(error, 2.0);

  // A reader created now still gets the last accepted calibration.
  auto late_part = dds::Participant::create({0, kProfiles, "evfuse_local", "it-calibration-late"});
  ASSERT_TRUE(late_part.ok());
  auto late = CalibSub::create(*late_part, s.calib_topic, "calibration_reader");
  ASSERT_TRUE(late.ok());
  const auto again = wait_for_calibration(*late, milliseconds(10000), nullptr);
  ASSERT_TRUE(again.has_value()) << "the late-joining reader got nothing";
  EXPECT_EQ(again->transform(), m->transform());
  EXPECT_EQ(again->header().seq(), m->header().seq());

  const std::string detail =
      wait_for_detail(*health, s.name, "calibration=ok", milliseconds(15000));
  EXPECT_NE(detail.find("calibration=ok"), std::string::npos) << detail;
  EXPECT_NE(detail.find("published=1"), std::string::npos) << detail;
  EXPECT_EQ(detail.find("baseline=0.000"), std::string::npos) << detail;
  std::cout << "health detail: " << detail << "\n";

  service.signal(SIGTERM);
  EXPECT_EQ(service.wait(milliseconds(30000)), 0) << service.err();
  for (auto* p : {&rgb, &driver}) {
    if (p->running()) p->signal(SIGTERM);
    EXPECT_EQ(p->wait(milliseconds(15000)), 0) << p->err();
  }
}

}  // namespace
}  // namespace evfuse::it
