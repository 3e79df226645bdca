// The detector service as a separate process over DDS, fed by evfuse-rgb_capture replaying a
// simulated recording (`evfuse simulate`, 2 s of 960x600 RGB at 25 fps) in real time; this test
// is the consumer of evfuse/detections/<instance> and evfuse/health.
//
// (a) Every published list equals, box for box (1e-4 px), what `evfuse detect --images` writes
//     for the same frame with the same YAML (the list's sequence number = the frame's index in
//     file-name order); stamps are the images' (their differences are the recording's), the
//     source bit is RGB; at 25 fps the detector keeps up (<= 10% of the frames dropped), and the
//     drops it reports in health equal the stale images plus sequence gaps of its run report.
// (b) A detector far slower than the camera (a YOLOv7-tiny-shaped graph at 640x640; this test
//     is the camera, 25 fps, and keeps its writer until the last list came back) always runs on
//     the newest image: most frames are dropped as stale or never delivered, every frame is
//     accounted for, lists carry the images' stamps, their sequence numbers only grow, and the
//     last frame is processed.
#include <signal.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "detector_models.hpp"
#include "evfuse/dds/publisher.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/detect/class_map.hpp"
#include "evfuse/io/openlabel.hpp"
#include "evfuse/msg/ImagePubSubTypes.h"
#include "evfuse/wire/detections.hpp"
#include "evfuse/wire/health.hpp"
#include "evfuse/wire/topics.hpp"

namespace evfuse::it {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

// The model under test: the shipped RGB model. Change it here only.
const fs::path kTrainedModel = EVFUSE_SOURCE_DIR "/deploy/models/rgb.onnx";

constexpr int kFrames = 50;  // 2 s at 25 fps

/// @brief The simulated recording and the models, made once for the whole suite.
struct Data {
  fs::path root = fs::temp_directory_path() / ("evfuse-it-detector-" + std::to_string(getpid()));
  fs::path sim = root / "sim";
  fs::path model = kTrainedModel;
  fs::path slow_model;                         // the YOLOv7-tiny-shaped graph
  std::map<std::uint64_t, Microseconds> t_us;  // frame index -> recording time
  bool ok = false;
};

Data& data() {
  static Data d = [] {
    Data out;
    fs::create_directories(out.root);
    const Outcome sim = run_evfuse({"simulate", "--out", out.sim.string(), "--seconds", "2",
                                    "--rgb-size", "960x600", "--rgb-fps", "25", "--quiet"});
    EXPECT_EQ(sim.code, 0) << sim.err;
    out.slow_model = make_graph(out.root, "slow", {"--layout", "yolov7_tiny"});
    std::ifstream csv(out.sim / "rgb_timestamps.csv");
    std::string line;
    std::getline(csv, line);  // header
    for (std::uint64_t i = 0; std::getline(csv, line); ++i) {
      out.t_us[i] = Microseconds{std::stoll(line.substr(line.find(',') + 1))};
    }
    out.ok = sim.code == 0 && out.t_us.size() == kFrames && fs::exists(out.model) &&
             fs::exists(out.slow_model);
    return out;
  }();
  return d;
}

class DetectorService : public ::testing::Test {
 protected:
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(data().root, ec);
  }
  void SetUp() override {
    if (!python_has_onnx()) FAIL() << kNeedOnnx << " (deploy/install-deps.sh installs it)";
    ASSERT_TRUE(data().ok) << "simulated recording or models missing";
  }
};

/// @brief The detector's and rgb_capture's configs for one run, with unique names and topics.
struct RunSetup {
  TempDir dir;
  std::string image_topic = unique("rgb/image");
  std::string detections_topic = unique("detections/rgb");
  std::string name = "detector_it_" + std::to_string(getpid());
  fs::path detector_yaml, capture_yaml, report, capture_report;

  explicit RunSetup(const fs::path& model) {
    report = dir.path / "detector_report.json";
    capture_report = dir.path / "capture_report.json";
    std::string d = read_text(kConfigDir + "/detector_rgb.yaml");
    d = replace_once(d, "../dds/evfuse_profiles.xml", kProfiles);
    d = replace_once(d, "name: detector_rgb", "name: " + name);
    d = replace_once(d, "health_rate_hz: 1.0", "health_rate_hz: 4.0");
    d = replace_once(d, "image_topic: evfuse/rgb/image", "image_topic: " + image_topic);
    d = replace_once(d, "model: ../models/rgb.onnx", "model: " + model.string());
    d = replace_once(d, "detections_topic: evfuse/detections/rgb",
                     "detections_topic: " + detections_topic);
    d = replace_once(d, "report_path: \"\"", "report_path: " + report.string());
    detector_yaml = dir.write("detector.yaml", d);
    std::string c = read_text(kConfigDir + "/rgb_capture.yaml");
    c = replace_once(c, "../dds/evfuse_profiles.xml", kProfiles);
    c = replace_once(c, "name: rgb_capture", "name: rgb_capture_it_" + std::to_string(getpid()));
    c = replace_once(c, "source: aravis", "source: files");
    c = replace_once(c, "  path: \"\"", "  path: " + (data().sim / "rgb").string());
    c = replace_once(c, "timestamps_csv: \"\"",
                     "timestamps_csv: " + (data().sim / "rgb_timestamps.csv").string());
    c = replace_once(c, "wait_for_subscribers_s: 0 ", "wait_for_subscribers_s: 20 ");
    c = replace_once(c, "topic: evfuse/rgb/image", "topic: " + image_topic);
    c = replace_once(c, "report_path: \"\"", "report_path: " + capture_report.string());
    capture_yaml = dir.write("rgb_capture.yaml", c);
  }
};

struct PipelineRun {
  std::vector<wire::DetectionList> lists;
  std::optional<wire::HealthReport> last_health;
  nlohmann::json report, capture_report;
};

std::string frame_file(std::uint64_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06llu.png", static_cast<unsigned long long>(index));
  return buf;
}

bool wait_for(const std::function<bool()>& done, milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(milliseconds(5));
  }
  return true;
}

/// @brief Starts the detector, then `feed` (the image source, which calls `drain` while it
/// runs); collects every list and the detector's health until the detector stopped.
PipelineRun run_pipeline(
    const RunSetup& s, std::shared_ptr<dds::Participant> part,
    const std::function<void(const std::function<void()>& drain, PipelineRun& run)>& feed) {
  PipelineRun run;
  auto dets =
      dds::Subscriber<wire::DetectionsTopic>::create(part, s.detections_topic, "detections_reader");
  auto health = dds::Subscriber<wire::HealthTopic>::create(part, "evfuse/health", "health_reader");
  EXPECT_TRUE(dets.ok() && health.ok());
  if (!dets.ok() || !health.ok()) return run;
  const std::function<void()> drain = [&] {
    auto b = dets->take(64);
    for (std::size_t i = 0; i < b->size(); ++i) {
      auto l = wire::from_msg((*b)[i]);
      EXPECT_TRUE(l.has_value());
      if (l) run.lists.push_back(std::move(*l));
    }
    auto h = health->take(64);
    for (std::size_t i = 0; i < h->size(); ++i) {
      wire::HealthReport r = wire::from_msg((*h)[i]);
      if (r.service == s.name) run.last_health = std::move(r);
    }
  };
  auto detector = start({service_binary("detector"), "--config", s.detector_yaml.string()});
  EXPECT_TRUE(wait_for([&] { return dets->matched() > 0; }, milliseconds(30000))) << detector.err();
  feed(drain, run);
  // The newest frame's list, then a full health period, before the stop.
  const auto settle = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (std::chrono::steady_clock::now() < settle) {
    drain();
    std::this_thread::sleep_for(milliseconds(5));
  }
  detector.signal(SIGTERM);
  EXPECT_EQ(detector.wait(milliseconds(20000)), 0) << detector.err();
  std::this_thread::sleep_for(milliseconds(300));  // the "stopping" health sample
  drain();
  if (fs::exists(s.report)) run.report = nlohmann::json::parse(read_text(s.report));
  return run;
}

/// @brief The images come from evfuse-rgb_capture replaying the recording in real time.
PipelineRun run_with_capture(const RunSetup& s) {
  auto part = dds::Participant::create({0, kProfiles, "evfuse_local", "it-detector"});
  EXPECT_TRUE(part.ok());
  if (!part.ok()) return {};
  return run_pipeline(s, part.value(), [&](const std::function<void()>& drain, PipelineRun& run) {
    auto capture = start({service_binary("rgb_capture"), "--config", s.capture_yaml.string()});
    std::optional<int> code;
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!code && std::chrono::steady_clock::now() < end) {
      drain();
      code = capture.wait(milliseconds(5));
    }
    EXPECT_EQ(code, 0) << capture.err();
    if (fs::exists(s.capture_report)) {
      run.capture_report = nlohmann::json::parse(read_text(s.capture_report));
    }
  });
}

using ImagePub = dds::Publisher<msg::ImagePubSubType>;

/// @brief One BGR8 image sample with the given header.
bool send(ImagePub& pub, const cv::Mat& bgr, std::uint64_t seq, Timestamp stamp) {
  auto loan = pub.loan();
  if (!loan) return false;
  msg::Image& m = **loan;
  const auto row = static_cast<std::uint32_t>(bgr.cols * 3);
  m.header().stamp_ns(to_wire_ns(stamp));
  m.header().seq(seq);
  m.header().sensor_id(1);
  m.header().reserved(0);
  m.sensor_t_us(0);
  m.width(static_cast<std::uint32_t>(bgr.cols));
  m.height(static_cast<std::uint32_t>(bgr.rows));
  m.step(row);
  m.encoding(EVFUSE_ENCODING_BGR8);
  m.data_size(row * static_cast<std::uint32_t>(bgr.rows));
  m.source_frame_id(0);
  for (int r = 0; r < bgr.rows; ++r) {
    std::memcpy(m.data().data() + static_cast<std::size_t>(r) * row, bgr.ptr(r), row);
  }
  m.checksum(0);
  return pub.publish(std::move(*loan));
}

/// @brief The images come from this test at 25 fps, the writer staying alive until the
/// detector has answered the last one. `stamps` gets the stamp of each frame.
PipelineRun run_with_test_camera(const RunSetup& s, std::vector<Timestamp>& stamps) {
  auto part = dds::Participant::create({0, kProfiles, "evfuse_local", "it-detector-camera"});
  EXPECT_TRUE(part.ok());
  if (!part.ok()) return {};
  auto pub = ImagePub::create(part.value(), s.image_topic, "sensor_writer");
  EXPECT_TRUE(pub.ok());
  if (!pub.ok()) return {};
  std::vector<cv::Mat> frames;
  for (int i = 0; i < kFrames; ++i) {
    frames.push_back(cv::imread((data().sim / "rgb" / frame_file(i)).string()));
  }
  return run_pipeline(s, part.value(), [&](const std::function<void()>& drain, PipelineRun& run) {
    EXPECT_TRUE(wait_for([&] { return pub->matched() > 0; }, milliseconds(15000)));
    std::this_thread::sleep_for(milliseconds(300));  // let the detector's reader match back
    auto next = std::chrono::steady_clock::now();
    for (std::uint64_t i = 0; i < kFrames; ++i) {
      stamps.push_back(CommonClock::now());
      EXPECT_TRUE(send(*pub, frames[i], i, stamps.back())) << "frame " << i;
      next += milliseconds(40);
      while (std::chrono::steady_clock::now() < next) {
        drain();
        std::this_thread::sleep_for(milliseconds(2));
      }
    }
    const bool last = wait_for(
        [&] {
          drain();
          return !run.lists.empty() && run.lists.back().meta.seq == kFrames - 1;
        },
        milliseconds(20000));
    EXPECT_TRUE(last) << "no list for the newest image";
  });
}

/// @brief `evfuse detect` with the same YAML on `images`: OpenLABEL frames by file name.
std::map<std::string, io::LabelFrame> offline(const RunSetup& s, const fs::path& images) {
  const fs::path out = s.dir.path / "offline.json";
  const Outcome r = run_evfuse({"detect", "--config", s.detector_yaml.string(), "--images",
                                images.string(), "--out", out.string(), "--quiet"},
                               milliseconds(240000));
  EXPECT_EQ(r.code, 0) << r.err;
  std::map<std::string, io::LabelFrame> frames;
  auto labels = io::read_openlabel(out);
  EXPECT_TRUE(labels.ok()) << (labels.ok() ? "" : labels.error().message);
  if (!labels.ok()) return frames;
  for (auto& f : labels->frames) frames[f.image_file_name] = std::move(f);
  return frames;
}

/// @brief The classes the model's detections are named with (its class map or TUMTraf's).
detect::ClassMap classes_of(const fs::path& model) {
  const fs::path beside = fs::path(model).replace_extension(".classes.yaml");
  if (fs::exists(beside)) {
    auto m = detect::ClassMap::load(beside);
    EXPECT_TRUE(m.ok());
    if (m.ok()) return m.value();
  }
  return detect::ClassMap::tumtraf();
}

/// @brief One published list against the offline frame: same boxes, classes and scores.
void expect_same(const wire::DetectionList& l, const io::LabelFrame& f,
                 const detect::ClassMap& classes) {
  ASSERT_EQ(l.detections.size(), f.objects.size()) << "frame " << l.meta.seq;
  std::vector<io::LabelObject> offline = f.objects;
  const auto key = [](double score, double x, double y) { return std::tuple(-score, x, y); };
  std::sort(offline.begin(), offline.end(), [&](const auto& a, const auto& b) {
    return key(*a.score, a.box.x_center, a.box.y_center) <
           key(*b.score, b.box.x_center, b.box.y_center);
  });
  std::vector<Detection> published = l.detections;
  const auto centre = [](const Detection& d) {
    return std::pair(double(d.box.x) + double(d.box.width) / 2,
                     double(d.box.y) + double(d.box.height) / 2);
  };
  std::sort(published.begin(), published.end(), [&](const auto& a, const auto& b) {
    return key(a.score, centre(a).first, centre(a).second) <
           key(b.score, centre(b).first, centre(b).second);
  });
  for (std::size_t i = 0; i < published.size(); ++i) {
    const Detection& p = published[i];
    const io::LabelObject& o = offline[i];
    EXPECT_EQ(classes.name(static_cast<int>(p.class_id)), o.type) << "frame " << l.meta.seq;
    EXPECT_NEAR(p.score, *o.score, 1e-6);
    EXPECT_NEAR(centre(p).first, o.box.x_center, 1e-4) << "frame " << l.meta.seq << " box " << i;
    EXPECT_NEAR(centre(p).second, o.box.y_center, 1e-4) << "frame " << l.meta.seq << " box " << i;
    EXPECT_NEAR(p.box.width, o.box.width, 1e-4) << "frame " << l.meta.seq << " box " << i;
    EXPECT_NEAR(p.box.height, o.box.height, 1e-4) << "frame " << l.meta.seq << " box " << i;
  }
}

/// @brief `key=` of a health detail string.
std::string detail_field(const std::string& detail, const std::string& key) {
  std::istringstream in(detail);
  for (std::string token; in >> token;) {
    if (token.rfind(key + "=", 0) == 0) return token.substr(key.size() + 1);
  }
  ADD_FAILURE() << "no " << key << "= in '" << detail << "'";
  return "";
}

/// @brief Stamps are the images': two lists differ by what their frames differ in the recording.
void expect_image_stamps(const std::vector<wire::DetectionList>& lists) {
  ASSERT_FALSE(lists.empty());
  const wire::DetectionList& first = lists.front();
  for (const wire::DetectionList& l : lists) {
    const Nanoseconds want = data().t_us.at(l.meta.seq) - data().t_us.at(first.meta.seq);
    EXPECT_EQ(l.meta.stamp - first.meta.stamp, want) << "frame " << l.meta.seq;
    EXPECT_EQ(l.meta.sensor_id, 1U);  // rgb_capture's output.sensor_id
    EXPECT_EQ(l.source, static_cast<std::uint32_t>(kSourceRgb));
  }
  // Capture stamps from this run, not the recording's own time base.
  EXPECT_LT(CommonClock::now() - first.meta.stamp, std::chrono::seconds(120));
}

/// @brief Health agrees with the run report: drops = stale + sequence gaps.
void expect_health_matches_report(const PipelineRun& run, const fs::path& model) {
  ASSERT_TRUE(run.last_health.has_value()) << "no health sample of the detector";
  const wire::HealthReport& h = *run.last_health;
  const auto stale = run.report["stale"].get<std::uint64_t>();
  const auto gaps = run.report["sequence_gaps"].get<std::uint64_t>();
  EXPECT_EQ(h.drops, stale + gaps);
  EXPECT_EQ(h.processed, run.report["processed"].get<std::uint64_t>());
  EXPECT_EQ(h.overwritten, run.report["overwritten"].get<std::uint64_t>());
  EXPECT_EQ(h.errors, 0U);
  EXPECT_EQ(detail_field(h.detail, "stale"), std::to_string(stale));
  EXPECT_EQ(detail_field(h.detail, "frames"), std::to_string(h.processed));
  EXPECT_EQ(detail_field(h.detail, "detections"),
            std::to_string(run.report["detections"].get<std::uint64_t>()));
  EXPECT_EQ(detail_field(h.detail, "model"), model.filename().string());
  EXPECT_GT(std::stod(detail_field(h.detail, "inference_p50_ms")), 0);
  EXPECT_GE(std::stod(detail_field(h.detail, "inference_p99_ms")),
            std::stod(detail_field(h.detail, "inference_p50_ms")));
  EXPECT_GT(std::stod(detail_field(h.detail, "letterbox_p50_ms")), 0);
  EXPECT_GE(std::stod(detail_field(h.detail, "decode_p50_ms")), 0);
}

TEST_F(DetectorService, PublishedBoxesEqualEvfuseDetectAndKeepUpAt25Fps) {
  RunSetup s(data().model);
  const auto reference = offline(s, data().sim / "rgb");
  ASSERT_EQ(reference.size(), static_cast<std::size_t>(kFrames));
  std::size_t boxes = 0;
  for (const auto& [name, f] : reference) boxes += f.objects.size();
  ASSERT_GT(boxes, 0U) << "the model finds nothing: the comparison would be empty";

  const PipelineRun run = run_with_capture(s);
  ASSERT_FALSE(run.report.is_null()) << "no detector report";
  EXPECT_EQ(run.capture_report["published"], kFrames) << run.capture_report.dump();
  const detect::ClassMap classes = classes_of(data().model);
  std::set<std::uint64_t> seen;
  for (const wire::DetectionList& l : run.lists) {
    ASSERT_LT(l.meta.seq, static_cast<std::uint64_t>(kFrames));
    EXPECT_TRUE(seen.insert(l.meta.seq).second) << "frame " << l.meta.seq << " twice";
    expect_same(l, reference.at(frame_file(l.meta.seq)), classes);
  }
  expect_image_stamps(run.lists);
  const auto stale = run.report["stale"].get<std::size_t>();
  const auto gaps = run.report["sequence_gaps"].get<std::size_t>();
  std::printf(
      "[detector 25 fps] %zu of %d frames published, stale %zu, gaps %zu, inference p50 "
      "%.2f ms p99 %.2f ms\n",
      run.lists.size(), kFrames, stale, gaps, run.report["inference"]["p50_ms"].get<double>(),
      run.report["inference"]["p99_ms"].get<double>());
  EXPECT_GE(run.lists.size(), static_cast<std::size_t>(kFrames * 9 / 10));  // keeps up
  EXPECT_LE(stale + gaps, static_cast<std::size_t>(kFrames / 10));
  EXPECT_EQ(run.report["published"].get<std::size_t>(), run.lists.size());
  EXPECT_EQ(run.report["processed"].get<std::size_t>(), run.lists.size());
  EXPECT_EQ(run.report["errors"], 0);
  expect_health_matches_report(run, data().model);
}

TEST_F(DetectorService, ASlowModelAlwaysRunsOnTheNewestImage) {
  RunSetup s(data().slow_model);
  std::vector<Timestamp> stamps;
  const PipelineRun run = run_with_test_camera(s, stamps);
  ASSERT_FALSE(run.report.is_null()) << "no detector report";
  ASSERT_FALSE(run.lists.empty());
  for (std::size_t i = 0; i < run.lists.size(); ++i) {
    const wire::DetectionList& l = run.lists[i];
    ASSERT_LT(l.meta.seq, stamps.size());
    EXPECT_EQ(l.meta.stamp, stamps[l.meta.seq]) << "frame " << l.meta.seq;
    if (i > 0) {
      EXPECT_GT(l.meta.seq, run.lists[i - 1].meta.seq) << "lists out of order";
    }
  }
  EXPECT_EQ(run.lists.back().meta.seq, static_cast<std::uint64_t>(kFrames - 1))
      << "the newest image was not processed last";
  const auto processed = run.report["processed"].get<std::size_t>();
  const auto stale = run.report["stale"].get<std::size_t>();
  const auto gaps = run.report["sequence_gaps"].get<std::size_t>();
  const auto overwritten = run.report["overwritten"].get<std::size_t>();
  std::printf(
      "[detector slow] %zu processed, %zu stale, %zu never delivered, %zu overwritten; "
      "inference p50 %.1f ms\n",
      processed, stale, gaps, overwritten, run.report["inference"]["p50_ms"].get<double>());
  EXPECT_EQ(processed, run.lists.size());
  EXPECT_GE(stale + gaps + overwritten, 10U) << "a 640x640 model at 25 fps cannot keep up";
  EXPECT_GT(stale, 0U) << "newer images waited: the older ones must count as stale";
  // Every frame is accounted for: processed, stale, never delivered or overwritten.
  EXPECT_EQ(processed + stale + gaps + overwritten, static_cast<std::size_t>(kFrames));
  EXPECT_EQ(run.report["frames_in"].get<std::size_t>() + gaps,
            static_cast<std::size_t>(kFrames) - overwritten);
  expect_health_matches_report(run, data().slow_model);

  // The lists it did publish equal `evfuse detect` on those frames.
  const fs::path picked = s.dir.path / "picked";
  fs::create_directories(picked);
  for (const auto& l : run.lists) {
    fs::create_symlink(data().sim / "rgb" / frame_file(l.meta.seq),
                       picked / frame_file(l.meta.seq));
  }
  const auto reference = offline(s, picked);
  const detect::ClassMap classes = classes_of(data().slow_model);
  for (const auto& l : run.lists) expect_same(l, reference.at(frame_file(l.meta.seq)), classes);
}

}  // namespace
}  // namespace evfuse::it
