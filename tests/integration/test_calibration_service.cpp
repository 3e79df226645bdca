// The calibration service over real DDS: a simulated day recording (evfuse simulate, known
// transform) replayed by evfuse-rgb_capture and evfuse-event_driver; evfuse-calibration (mode
// once) publishes an ExtrinsicCalibration close to the ground truth, a late-joining reader still
// gets it (transient local), and the service reports the alignment baseline on evfuse/health;
// a second recording from a moved event camera makes it report drift and recalibrate.
#include <signal.h>

#include <iomanip>
#include <map>
#include <optional>
#include <sstream>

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

// Two simulated day recordings with transforms the test chooses: A, and B = A with the event
// camera moved (the RGB image of every event pixel shifted by kShift RGB px).
constexpr double kShiftX = 8, kShiftY = -6;
const std::array<double, 9> kTransformA = {1.2643, -0.0213, 101.6,    0.0212, 1.2508,
                                           -11.8,  2.0e-05, -1.2e-05, 1};

std::array<double, 9> shifted(const std::array<double, 9>& t, double dx, double dy) {
  auto s = t;
  for (int c = 0; c < 3; ++c) {
    s[c] += dx * t[6 + c];
    s[3 + c] += dy * t[6 + c];
  }
  return s;
}

std::string joined(const std::array<double, 9>& t) {
  std::string s;
  for (double v : t) {
    std::ostringstream o;
    o << std::setprecision(9) << v;
    s += (s.empty() ? "" : ",") + o.str();
  }
  return s;
}

/// Simulates recording A (and B) into `dir` (in parallel).
void simulate(const std::filesystem::path& dir, bool with_b) {
  auto sim = [this_dir = dir](const std::string& out, const std::string& seed,
                              const std::string& seconds, const std::array<double, 9>& t) {
    return start({kEvfuse, "simulate", "--out", (this_dir / out).string(), "--seconds", seconds,
                  "--seed", seed, "--scene", "day", "--rgb-size", "960x600", "--rgb-fps", "25",
                  "--transform", joined(t), "--quiet"});
  };
  auto a = sim("a", "1", "3", kTransformA);
  std::optional<Subprocess> b;
  if (with_b) b.emplace(sim("b", "2", "4", shifted(kTransformA, kShiftX, kShiftY)));
  ASSERT_EQ(a.wait(std::chrono::milliseconds(120000)), 0) << a.err();
  if (b) {
    ASSERT_EQ(b->wait(std::chrono::milliseconds(120000)), 0) << b->err();
  }
}

struct ServiceSetup {
  TempDir dir;
  std::string rgb_topic = unique("rgb"), events_topic = unique("events");
  std::string triggers_topic = unique("triggers"), calib_topic = unique("extrinsic");
  std::string name = "calibration-it-" + std::to_string(getpid());
  std::filesystem::path calib_cfg, result = dir.path / "latest_calibration.yaml";

  explicit ServiceSetup(const std::map<std::string, std::string>& overrides = {}) {
    calib_cfg = dir.write("calibration.yaml", calibration_config(overrides));
  }

  /// The two replays of `sim` with a shared start `lead_ms` from now (recording time 0 at that
  /// moment on the common clock), so RGB stamps and event stamps describe the same recording
  /// time; a quarter of real time keeps the service fed without loss on two shared cores. Both
  /// wait for their first subscriber and exit at the end of the recording.
  struct Replay {
    Subprocess rgb, driver;
    void stop() {
      for (auto* p : {&rgb, &driver}) {
        if (p->running()) p->signal(SIGTERM);
        EXPECT_EQ(p->wait(std::chrono::milliseconds(15000)), 0) << p->err();
      }
    }
  };
  Replay replay(const std::filesystem::path& sim, std::uint64_t lead_ms) {
    const std::uint64_t ms = to_wire_ns(CommonClock::now()) / 1'000'000 + lead_ms;
    const std::string start_at =
        std::to_string(ms / 1000) + "." + std::to_string(1000 + ms % 1000).substr(1);
    const std::string tag = sim.filename().string() + std::to_string(ms);
    const auto rgb_cfg = dir.write("rgb_capture_" + tag + ".yaml", rgb_config(sim, start_at));
    const auto driver_cfg =
        dir.write("event_driver_" + tag + ".yaml", driver_config(sim, start_at));
    return {start({service_binary("rgb_capture"), "--config", rgb_cfg.string()}),
            start({service_binary("event_driver"), "--config", driver_cfg.string()})};
  }

  std::string rgb_config(const std::filesystem::path& sim, const std::string& start_at) const {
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

  std::string driver_config(const std::filesystem::path& sim, const std::string& start_at) const {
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

  std::string calibration_config(const std::map<std::string, std::string>& overrides) const {
    std::string s = read_text(kConfigDir + "/calibration.yaml");
    s = replace(s, "../dds/evfuse_profiles.xml", kProfiles);
    s = replace(s, "name: calibration ", "name: " + name + " ");
    s = replace(s, "config: calibration_algorithm.yaml",
                "config: " + kConfigDir + "/calibration_algorithm.yaml");
    s = replace(s, "rgb_topic: evfuse/rgb/image", "rgb_topic: " + rgb_topic);
    s = replace(s, "events_topic: evfuse/events/packets", "events_topic: " + events_topic);
    s = replace(s, "period_s: 2.0", "period_s: 1.0");
    s = replace(s, "window_s: 4.0", "window_s: 2.9");  // the whole 3 s recording
    s = replace(s, "max_fps: 12.5", "max_fps: 25");
    s = replace(s, "result_path: \"\"", "result_path: " + result.string());
    for (const auto& [from, to] : overrides) s = replace(s, from, to);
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

/// The first health sample of `name` whose detail satisfies `done` (or the last one seen).
template <typename Pred>
msg::ServiceHealth wait_for_health(dds::Subscriber<msg::ServiceHealthPubSubType>& health,
                                   const std::string& name, Pred done, milliseconds limit) {
  msg::ServiceHealth last;
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (!health.wait(milliseconds(100))) continue;
    auto b = health.take(16);
    for (std::size_t i = 0; i < b->size(); ++i) {
      if ((*b)[i].service() != name) continue;
      last = (*b)[i];
      if (done(std::string(last.detail()))) return last;
    }
  }
  return last;
}

bool has(std::string_view detail, std::string_view what) {
  return detail.find(what) != std::string_view::npos;
}

/// Calibration and health readers on a participant of their own.
struct Readers {
  explicit Readers(const std::string& calib_topic) {
    auto p = dds::Participant::create({0, kProfiles, "evfuse_local", "it-calibration"});
    EXPECT_TRUE(p.ok()) << p.error().message;
    part = p.value();
    auto c = CalibSub::create(part, calib_topic, "calibration_reader");
    auto h = dds::Subscriber<msg::ServiceHealthPubSubType>::create(part, "evfuse/health",
                                                                   "health_reader");
    EXPECT_TRUE(c.ok() && h.ok());
    calib.emplace(std::move(c.value()));
    health.emplace(std::move(h.value()));
  }
  std::shared_ptr<dds::Participant> part;
  std::optional<CalibSub> calib;
  std::optional<dds::Subscriber<msg::ServiceHealthPubSubType>> health;
};

double report(const msg::ExtrinsicCalibration& m, const std::array<double, 9>& truth,
              const char* what) {
  const std::vector<double> t(truth.begin(), truth.end());
  const double error = mean_grid_distance(m.transform(), t, 640, 480);
  std::cout << what << ": mean grid distance to the truth " << error << " RGB px, status "
            << m.status() << ", reprojection error " << m.reprojection_error_px() << " px, "
            << m.inliers() << " inliers\n";
  return error;
}

TEST(CalibrationService, PublishesTheSimulatedTransformToLateJoinersToo) {
  ServiceSetup s;
  ASSERT_NO_FATAL_FAILURE(simulate(s.dir.path, false));
  Readers r(s.calib_topic);
  // The replays wait for their first subscriber: the calibration service, started last, so both
  // start at (nearly) the same moment.
  auto replay = s.replay(s.dir.path / "a", 6000);
  std::this_thread::sleep_for(milliseconds(1500));
  auto service = start({service_binary("calibration"), "--config", s.calib_cfg.string()});

  const auto m = wait_for_calibration(*r.calib, milliseconds(80000), &service);
  ASSERT_TRUE(m.has_value()) << "no calibration arrived\n" << service.err();
  EXPECT_TRUE(m->status() == EVFUSE_CALIB_STATUS_REFINED ||
              m->status() == EVFUSE_CALIB_STATUS_COARSE);
  EXPECT_EQ(m->event_width(), 640u);
  EXPECT_EQ(m->event_height(), 480u);
  EXPECT_EQ(m->rgb_width(), 960u);
  EXPECT_EQ(m->rgb_height(), 600u);
  EXPECT_GT(m->inliers(), 100u);
  EXPECT_LE(m->reprojection_error_px(), 4.0);
  EXPECT_LT(report(*m, kTransformA, "calibration of A"), 2.0);

  // output.result_path holds the same transform, in the format `evfuse calibrate --eval` reads
  // (written right after the DDS write).
  for (int i = 0; i < 100 && !std::filesystem::exists(s.result); ++i) {
    std::this_thread::sleep_for(milliseconds(50));
  }
  ASSERT_TRUE(std::filesystem::exists(s.result)) << s.result;
  const auto saved = YAML::LoadFile(s.result.string());
  EXPECT_EQ(saved["source"].as<std::string>(), "evfuse-calibration");
  EXPECT_EQ(saved["status"].as<std::string>(), "ok");
  const auto saved_t = saved["transform"].as<std::vector<double>>();
  ASSERT_EQ(saved_t.size(), 9u);
  for (std::size_t k = 0; k < 9; ++k) EXPECT_DOUBLE_EQ(saved_t[k], m->transform()[k]) << k;
  auto eval = start({kEvfuse, "calibrate", "--out", s.result.string(), "--eval",
                     (s.dir.path / "a" / "calibration_gt.yaml").string(), "--json"});
  ASSERT_EQ(eval.wait(milliseconds(10000)), 0) << eval.err();
  const double eval_mean = last_json(eval.out())["eval"]["mean_px"].get<double>();
  EXPECT_NEAR(
      eval_mean,
      mean_grid_distance(m->transform(), {kTransformA.begin(), kTransformA.end()}, 640, 480), 0.01);

  // A reader created now still gets the last accepted calibration.
  auto late_part = dds::Participant::create({0, kProfiles, "evfuse_local", "it-calibration-late"});
  ASSERT_TRUE(late_part.ok());
  auto late = CalibSub::create(*late_part, s.calib_topic, "calibration_reader");
  ASSERT_TRUE(late.ok());
  const auto again = wait_for_calibration(*late, milliseconds(10000), nullptr);
  ASSERT_TRUE(again.has_value()) << "the late-joining reader got nothing";
  EXPECT_EQ(again->transform(), m->transform());
  EXPECT_EQ(again->header().seq(), m->header().seq());

  // The monitor's first check after the publication sets the alignment baseline.
  const auto h = wait_for_health(
      *r.health, s.name,
      [](const std::string& d) { return has(d, "calibration=ok") && !has(d, "baseline=0.000"); },
      milliseconds(30000));
  EXPECT_TRUE(has(h.detail().to_string(), "calibration=ok")) << h.detail();
  EXPECT_TRUE(has(h.detail().to_string(), "published=1")) << h.detail();
  EXPECT_FALSE(has(h.detail().to_string(), "baseline=0.000")) << h.detail();
  EXPECT_EQ(h.state(), "running");
  std::cout << "health detail: " << h.detail() << "\n";

  service.signal(SIGTERM);
  EXPECT_EQ(service.wait(milliseconds(30000)), 0) << service.err();
  replay.stop();
}

// Recording A, then recording B from the moved event camera: the published transform no longer
// aligns the edges, the monitor reports drift (detail calibration=drift, state degraded), and the
// recalibration it starts publishes B's transform.
TEST(CalibrationService, ReportsDriftAndRecalibratesWhenTheEventCameraMoves) {
  ServiceSetup s(std::map<std::string, std::string>{{"confirm: 3 ", "confirm: 2 "}});
  ASSERT_NO_FATAL_FAILURE(simulate(s.dir.path, true));
  Readers r(s.calib_topic);
  auto replay_a = s.replay(s.dir.path / "a", 6000);
  std::this_thread::sleep_for(milliseconds(1500));
  auto service = start({service_binary("calibration"), "--config", s.calib_cfg.string()});
  const auto first = wait_for_calibration(*r.calib, milliseconds(80000), &service);
  ASSERT_TRUE(first.has_value()) << "no calibration of A arrived\n" << service.err();
  EXPECT_LT(report(*first, kTransformA, "calibration of A"), 2.0);
  const auto ok = wait_for_health(
      *r.health, s.name, [](const std::string& d) { return !has(d, "baseline=0.000"); },
      milliseconds(30000));
  ASSERT_FALSE(has(ok.detail().to_string(), "baseline=0.000")) << ok.detail();
  std::cout << "after A: " << ok.detail() << "\n";
  EXPECT_EQ(replay_a.rgb.wait(milliseconds(30000)), 0) << replay_a.rgb.err();
  EXPECT_EQ(replay_a.driver.wait(milliseconds(30000)), 0) << replay_a.driver.err();

  // B restarts the event sensor time: the service starts its buffers again and keeps scoring
  // the published transform on the new data.
  auto replay_b = s.replay(s.dir.path / "b", 3000);
  const auto drift = wait_for_health(
      *r.health, s.name, [](const std::string& d) { return has(d, "calibration=drift"); },
      milliseconds(40000));
  ASSERT_TRUE(has(drift.detail().to_string(), "calibration=drift")) << drift.detail() << "\n"
                                                                    << service.err();
  EXPECT_EQ(drift.state(), "degraded");
  std::cout << "on B: " << drift.detail() << "\n";

  const auto second = wait_for_calibration(*r.calib, milliseconds(80000), &service);
  ASSERT_TRUE(second.has_value()) << "no recalibration arrived\n" << service.err();
  EXPECT_EQ(second->header().seq(), first->header().seq() + 1);
  const auto truth_b = shifted(kTransformA, kShiftX, kShiftY);
  EXPECT_LT(report(*second, truth_b, "recalibration on B"), 2.0);
  EXPECT_GT(report(*second, kTransformA, "recalibration on B vs A"), 5.0);
  const auto back = wait_for_health(
      *r.health, s.name, [](const std::string& d) { return has(d, "calibration=ok"); },
      milliseconds(15000));
  EXPECT_TRUE(has(back.detail().to_string(), "published=2")) << back.detail();
  EXPECT_EQ(back.state(), "running");

  service.signal(SIGTERM);
  EXPECT_EQ(service.wait(milliseconds(30000)), 0) << service.err();
  replay_b.stop();
}

}  // namespace
}  // namespace evfuse::it
