// A real recording through event_driver and event_frames, two processes over DDS: every decoded
// event arrives, every published frame equals the one computed offline from the same file, and
// trigger edges arrive on their topic; aligned frames follow the newest published extrinsic
// calibration.
#include <signal.h>

#include <functional>
#include <map>

#include <opencv2/core.hpp>

#include "evfuse/config/document.hpp"
#include "evfuse/dds/publisher.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/events/alignment.hpp"
#include "evfuse/events/config.hpp"
#include "evfuse/events/filter_chain.hpp"
#include "evfuse/io/reader.hpp"
#include "evfuse/msg/ExtrinsicPubSubTypes.h"
#include "evfuse/msg/ImagePubSubTypes.h"
#include "evfuse/msg/TriggersPubSubTypes.h"
#include "helpers.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;
const std::string kData = EVFUSE_SHARED_DATA_DIR "/events";

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (auto pos = s.find(from); pos != std::string::npos; pos = s.find(from, pos + to.size())) {
    s.replace(pos, from.size(), to);
  }
  return s;
}

struct PipelineSetup {
  TempDir dir;
  std::string events_topic = unique("events");
  std::string triggers_topic = unique("triggers");
  std::string frame_topic = unique("frames");
  std::filesystem::path driver_cfg, frames_cfg, report;

  /// Aligned output: frames warped into a `rgb` image, transforms taken from `calib_topic`.
  struct Aligned {
    cv::Size rgb;
    std::string calib_topic;
  };

  PipelineSetup(const std::string& recording, SensorSize sensor, int min_events,
                const std::optional<Aligned>& aligned = std::nullopt) {
    report = dir.path / "report.json";
    auto common = [&](std::string s) {
      s = replace_all(s, "../dds/evfuse_profiles.xml", kProfiles);
      s = replace_all(s, "evfuse/events/packets", events_topic);
      s = replace_all(s, "evfuse/events/triggers", triggers_topic);
      return replace_all(s, "evfuse/events/frame", frame_topic);
    };
    std::string d = common(read_text(kConfigDir + "/event_driver.yaml"));
    d = replace_all(d, "../../../shared/data/events/gen3_640x480.evt2.raw", recording);
    driver_cfg = dir.write("event_driver.yaml", d);
    std::string f = common(read_text(kConfigDir + "/event_frames.yaml"));
    f = replace_all(f, "calibration_topic: evfuse/calibration/extrinsic",
                    "calibration_topic: " + (aligned ? aligned->calib_topic : "\"\""));
    if (aligned) {
      f = replace_all(f, "  enabled: false\n  rgb_width: 1920",
                      "  enabled: true\n  rgb_width: " + std::to_string(aligned->rgb.width));
      f = replace_all(f, "rgb_height: 1200", "rgb_height: " + std::to_string(aligned->rgb.height));
    }
    f = replace_all(f, "report_path: \"\"", "report_path: \"" + report.string() + "\"");
    f = replace_all(f, "width: 640 ", "width: " + std::to_string(sensor.width) + " ");
    f = replace_all(f, "height: 480", "height: " + std::to_string(sensor.height));
    f = replace_all(f, "min_events: 30", "min_events: " + std::to_string(min_events));
    frames_cfg = dir.write("event_frames.yaml", f);
  }
};

/// @brief The frames event_frames should publish, computed offline with the same YAML.
struct Offline {
  std::map<std::int64_t, cv::Mat> frames;
  std::uint64_t events = 0;  ///< events the driver publishes (after its time guard)
};

Offline offline_frames(const std::string& recording, const PipelineSetup& s, SensorSize sensor) {
  const auto& frames_cfg = s.frames_cfg;
  auto driver_doc = config::Document::open(s.driver_cfg);
  EXPECT_TRUE(driver_doc.ok());
  events::TimeGuard guard(events::time_guard_from_yaml(driver_doc->root().section("time_guard")));
  auto doc = config::Document::open(frames_cfg);
  EXPECT_TRUE(doc.ok());
  events::FilterChain chain(events::filter_chain_from_yaml(doc->root().section("filters"), sensor));
  events::Accumulator acc(
      events::accumulator_from_yaml(doc->root().section("accumulation"), sensor));
  io::EventFileReader reader;
  EXPECT_TRUE(reader.open(recording).ok());
  std::vector<Event> ev, ordered, kept;
  std::vector<TriggerEvent> trig;
  std::vector<events::Frame> frames;
  Offline out;
  Microseconds last{};
  std::optional<Microseconds> first;
  while (true) {
    ev.clear();
    auto n = reader.read_next(ev, trig, 1 << 16);
    if (!n.ok() || n.value() == 0) break;
    ordered.clear();
    guard.process(ev, ordered);
    out.events += ordered.size();
    kept.clear();
    chain.process(ordered, kept);
    acc.push(kept, frames);
    if (!ordered.empty()) {
      if (!first) first = ordered.front().t;
      last = ordered.back().t;
    }
  }
  // event_frames flushes at each packet's end: the driver's slices are packet_duration_s long
  // from the first event, so the last one ends after the last event, on that grid.
  if (first) {
    const auto d = std::chrono::duration_cast<Microseconds>(
        driver_doc->root().section("output").get_seconds("packet_duration_s"));
    last = *first + d * ((last - *first) / d + 1);
  }
  acc.flush(last, frames);
  for (auto& f : frames) out.frames[f.t.count()] = f.image;
  return out;
}

struct Received {
  std::map<std::int64_t, cv::Mat> frames;
  std::vector<std::pair<std::int64_t, int>> triggers;
};

/// Runs event_frames and event_driver; `on_frame(count)` is called after each received frame.
Received run_pipeline(
    const PipelineSetup& s, const std::function<void(std::size_t)>& on_frame = [](std::size_t) {}) {
  auto part = dds::Participant::create({0, kProfiles, "evfuse_local", "it-consumer"});
  EXPECT_TRUE(part.ok());
  auto frames =
      dds::Subscriber<msg::ImagePubSubType>::create(*part, s.frame_topic, "sensor_reader");
  auto trig = dds::Subscriber<msg::TriggerPacketPubSubType>::create(*part, s.triggers_topic,
                                                                    "triggers_reader");
  EXPECT_TRUE(frames.ok() && trig.ok());
  auto ef = start({service_binary("event_frames"), "--config", s.frames_cfg.string()});
  std::this_thread::sleep_for(milliseconds(500));
  auto ed = start({service_binary("event_driver"), "--config", s.driver_cfg.string()});
  Received r;
  const auto deadline = std::chrono::steady_clock::now() + milliseconds(30000);
  bool driver_done = false;
  auto drain_until = std::chrono::steady_clock::time_point::max();
  while (std::chrono::steady_clock::now() < std::min(deadline, drain_until)) {
    if (frames->wait(milliseconds(20))) {
      auto b = frames->take(8);
      for (std::size_t i = 0; i < b->size(); ++i) {
        const auto& m = (*b)[i];
        cv::Mat img(static_cast<int>(m.height()), static_cast<int>(m.width()), CV_8UC1,
                    const_cast<std::uint8_t*>(m.data().data()));
        cv::Mat copy = img.clone();
        if (!b->still_valid(i)) continue;
        r.frames[m.sensor_t_us()] = copy;
        on_frame(r.frames.size());
      }
    }
    auto tb = trig->take(8);
    for (std::size_t i = 0; i < tb->size(); ++i) {
      for (std::uint32_t k = 0; k < (*tb)[i].count(); ++k) {
        r.triggers.emplace_back((*tb)[i].edges()[k].t_us(), (*tb)[i].edges()[k].value());
      }
    }
    if (!driver_done && !ed.running()) {
      driver_done = true;
      EXPECT_EQ(ed.wait(milliseconds(0)), 0) << ed.err();
      drain_until = std::chrono::steady_clock::now() + milliseconds(1500);
    }
  }
  EXPECT_TRUE(driver_done) << "event_driver did not finish";
  ef.signal(SIGTERM);
  EXPECT_EQ(ef.wait(milliseconds(10000)), 0) << ef.err();
  return r;
}

void expect_recording_matches_offline(const std::string& recording, SensorSize sensor,
                                      int min_events, std::size_t expected_triggers) {
  PipelineSetup s(recording, sensor, min_events);
  const auto decoded = io::inspect(recording);
  ASSERT_TRUE(decoded.ok());
  const Received r = run_pipeline(s);

  const auto report = nlohmann::json::parse(read_text(s.report));
  const Offline offline = offline_frames(recording, s, sensor);
  EXPECT_EQ(report["events_received"].get<std::uint64_t>(), offline.events);
  if (decoded->errors == 0) {
    EXPECT_EQ(offline.events, decoded->events);  // the guard drops nothing from clean files
  }
  EXPECT_EQ(report["sequence_gaps"], 0);
  EXPECT_EQ(report["overwritten"], 0);
  EXPECT_EQ(report["malformed_packets"], 0);

  ASSERT_FALSE(offline.frames.empty());
  EXPECT_EQ(report["frames_published"].get<std::size_t>(), offline.frames.size());
  EXPECT_EQ(r.frames.size(), offline.frames.size());
  for (const auto& [t, img] : r.frames) {
    auto it = offline.frames.find(t);
    ASSERT_NE(it, offline.frames.end()) << "frame at t=" << t << " not computed offline";
    ASSERT_EQ(img.size(), it->second.size());
    EXPECT_EQ(cv::countNonZero(img != it->second), 0) << "frame at t=" << t << " differs";
  }
  EXPECT_EQ(r.triggers.size(), expected_triggers);
}

void expect_pipeline_matches_offline(const std::string& name, SensorSize sensor, int min_events,
                                     std::size_t expected_triggers) {
  const std::string recording = kData + "/" + name;
  if (!std::filesystem::exists(recording)) GTEST_SKIP() << "missing test data: " << recording;
  expect_recording_matches_offline(recording, sensor, min_events, expected_triggers);
}

TEST(EventPipeline, Evt2RecordingArrivesCompleteAndFramesMatchOffline) {
  expect_pipeline_matches_offline("gen3_640x480.evt2.raw", {640, 480}, 30, 0);
}

TEST(EventPipeline, Evt3RecordingWithTriggers) {
  // Sparse recording: the paper's E = 30 keeps nothing, so use E = 3.
  expect_pipeline_matches_offline("evt3_with_triggers_1280x720.raw", {1280, 720}, 3, 2);
}

}  // namespace
}  // namespace evfuse::it

namespace evfuse::it {
namespace {

TEST(EventPipeline, DamagedRecordingIsDecodedUpToTheDamageAndNothingCrashes) {
  const std::string original = kData + "/gen3_640x480.evt2.raw";
  if (!std::filesystem::exists(original)) GTEST_SKIP() << "missing test data: " << original;
  TempDir dir;
  std::string bytes = read_text(original);
  for (std::size_t i = 0; i < 256; ++i) bytes[bytes.size() / 3 + 4 * i + 3] = '\xF0';
  bytes.resize(bytes.size() - 2);
  const auto damaged = dir.write("damaged.evt2.raw", bytes);
  const auto summary = io::inspect(damaged);
  ASSERT_TRUE(summary.ok());
  ASSERT_GT(summary->errors, 0u);
  expect_recording_matches_offline(damaged.string(), {640, 480}, 30, 0);
}

msg::ExtrinsicCalibration calibration(const cv::Matx33d& t, std::uint64_t seq) {
  msg::ExtrinsicCalibration m;
  m.header().seq(seq);
  m.status(EVFUSE_CALIB_STATUS_REFINED);
  m.event_width(640);
  m.event_height(480);
  m.rgb_width(960);
  m.rgb_height(600);
  for (int k = 0; k < 9; ++k) m.transform()[static_cast<std::size_t>(k)] = t.val[k];
  return m;
}

// A calibration published before event_frames starts (transient local) replaces the YAML's
// transform; one published mid-stream replaces that: every received frame equals the offline
// frame warped with one of the three transforms, in that order, and the last two both occur.
TEST(EventPipeline, AlignedFramesFollowTheNewestPublishedCalibration) {
  TempDir sim_dir;
  const auto sim = sim_dir.path / "sim";
  auto simulate = start({kEvfuse, "simulate", "--out", sim.string(), "--seconds", "2", "--seed",
                         "3", "--rgb-size", "320x200", "--rgb-fps", "10", "--quiet"});
  ASSERT_EQ(simulate.wait(milliseconds(60000)), 0) << simulate.err();
  const std::string recording = (sim / "events.raw").string();
  const cv::Size rgb(960, 600);
  const std::string calib_topic = unique("extrinsic");
  const PipelineSetup s(recording, {640, 480}, 30, PipelineSetup::Aligned{rgb, calib_topic});
  {  // replay at half speed: 101 frames (50 Hz) over 4 s
    const std::string d = replace_all(read_text(s.driver_cfg), "speed: 1.0", "speed: 0.5");
    s.dir.write("event_driver.yaml", d);
  }
  const std::vector<cv::Matx33d> transforms = {
      {3, 0, 0, 0, 2.5, 0, 0, 0, 1},  // the YAML default (before any calibration)
      {1.25, 0.02, 100, -0.02, 1.25, -10, 0, 0, 1},
      {1.25, 0.02, 108, -0.02, 1.25, -16, 1e-5, 0, 1}};

  auto part = dds::Participant::create({0, kProfiles, "evfuse_local", "it-calibration"});
  ASSERT_TRUE(part.ok());
  auto pub = dds::Publisher<msg::ExtrinsicCalibrationPubSubType>::create(*part, calib_topic,
                                                                         "calibration_writer");
  ASSERT_TRUE(pub.ok()) << pub.error().message;
  ASSERT_TRUE(pub->write(calibration(transforms[1], 0)));
  bool second_sent = false;
  const Received r = run_pipeline(s, [&](std::size_t n) {
    if (n == 30 && !second_sent) second_sent = pub->write(calibration(transforms[2], 1));
  });
  ASSERT_TRUE(second_sent) << "fewer than 30 frames arrived: " << r.frames.size();

  const Offline offline = offline_frames(recording, s, {640, 480});
  std::vector<events::EventAligner> aligners;
  for (const auto& t : transforms) {
    events::EventAligner::Params p;
    p.rgb_size = rgb;
    p.transform = t;
    aligners.emplace_back(p);
  }
  std::vector<int> phases;  // the one transform each frame matches, in time order
  std::size_t ambiguous = 0;
  for (const auto& [t, img] : r.frames) {
    auto it = offline.frames.find(t);
    ASSERT_NE(it, offline.frames.end()) << "frame at t=" << t << " not computed offline";
    std::vector<int> matches;
    for (std::size_t k = 0; k < aligners.size(); ++k) {
      cv::Mat warped;
      aligners[k].warp(it->second, warped);
      ASSERT_EQ(warped.size(), img.size());
      if (cv::countNonZero(warped != img) == 0) matches.push_back(static_cast<int>(k));
    }
    ASSERT_FALSE(matches.empty()) << "frame at t=" << t << " matches no transform";
    if (matches.size() > 1) {
      ++ambiguous;  // e.g. an empty frame
      continue;
    }
    phases.push_back(matches[0]);
  }
  EXPECT_TRUE(std::is_sorted(phases.begin(), phases.end())) << "a frame used an older transform";
  const auto count = [&](int k) { return std::count(phases.begin(), phases.end(), k); };
  std::cout << r.frames.size() << " frames: " << count(0) << " with the YAML transform, "
            << count(1) << " with the first calibration, " << count(2) << " with the second, "
            << ambiguous << " ambiguous\n";
  EXPECT_GT(count(1), 0);
  EXPECT_GT(count(2), 40);  // of about 70 after the switch
}

}  // namespace
}  // namespace evfuse::it
