// rgb_capture against Aravis' fake GigE Vision camera on 127.0.0.1 (in this process, with a fill
// pattern this test controls), over the real GVCP/GVSP stream path: frames arrive pixel-exact on
// the image topic in this process at the requested rate, the 16-bit frame id wraps (the fake
// camera starts at 65400), and a camera stopped and restarted mid-stream is picked up again.
// Also: replay of an image folder and a video file, and a camera missing at start.
#include <arv.h>
#include <signal.h>

#include <atomic>
#include <cstring>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "evfuse/core/checksum.hpp"
#include "evfuse/core/stats.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/msg/HealthPubSubTypes.h"
#include "evfuse/msg/ImagePubSubTypes.h"
#include "evfuse/vision/intrinsics.hpp"
#include "helpers.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;
using SteadyClock = std::chrono::steady_clock;

constexpr int kWidth = 1920, kHeight = 1200, kPatterns = 16;

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (auto pos = s.find(from); pos != std::string::npos; pos = s.find(from, pos + to.size())) {
    s.replace(pos, from.size(), to);
  }
  return s;
}

/// BayerRG8 pattern k: raw(x, y) = (x + 2y + 16k) mod 256.
cv::Mat pattern(int k, int w, int h) {
  cv::Mat raw(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x)
      raw.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(x + 2 * y + 16 * k);
  }
  return raw;
}

/// The 16 BGR images the capture must publish (OpenCV demosaicing of BayerRG8 = R G / G B).
const std::vector<cv::Mat>& expected_patterns() {
  static const std::vector<cv::Mat> images = [] {
    std::vector<cv::Mat> v;
    for (int k = 0; k < kPatterns; ++k) {
      cv::Mat bgr;
      cv::cvtColor(pattern(k, kWidth, kHeight), bgr, cv::COLOR_BayerBG2BGR);
      v.push_back(bgr);
    }
    return v;
  }();
  return images;
}

/// Aravis' GigE Vision fake camera, served from this process on 127.0.0.1:3956.
class FakeCamera {
 public:
  explicit FakeCamera(const char* serial) {
    ramp_.resize(kWidth + 2 * kHeight + 16 * kPatterns + 256);
    for (std::size_t i = 0; i < ramp_.size(); ++i) ramp_[i] = static_cast<std::uint8_t>(i);
    fake_ = arv_gv_fake_camera_new("127.0.0.1", serial);
    arv_fake_camera_set_fill_pattern(arv_gv_fake_camera_get_fake_camera(fake_), &FakeCamera::fill,
                                     this);
  }
  ~FakeCamera() { g_object_unref(fake_); }
  FakeCamera(const FakeCamera&) = delete;
  FakeCamera& operator=(const FakeCamera&) = delete;
  bool running() const { return arv_gv_fake_camera_is_running(fake_) != 0; }

 private:
  static void fill(ArvBuffer* b, void* self, guint32, guint32, ArvPixelFormat) {
    const auto* cam = static_cast<FakeCamera*>(self);
    const int w = arv_buffer_get_image_width(b), h = arv_buffer_get_image_height(b);
    const int k = static_cast<int>(arv_buffer_get_frame_id(b) % kPatterns);
    // The fake camera checked that the buffer holds width x height bytes before this call; the
    // size arv_buffer_get_data() reports is the received size, still 0 here.
    auto* data = static_cast<std::uint8_t*>(const_cast<void*>(arv_buffer_get_data(b, nullptr)));
    for (int y = 0; y < h; ++y) {
      std::memcpy(data + static_cast<std::size_t>(y) * w, &cam->ramp_[(2 * y + 16 * k) % 256],
                  static_cast<std::size_t>(w));
    }
  }

  ArvGvFakeCamera* fake_ = nullptr;
  std::vector<std::uint8_t> ramp_;
};

struct Frame {
  std::uint64_t seq = 0, stamp_ns = 0, frame_id = 0;
  SteadyClock::time_point received;
  bool exact = false, checksum_ok = false;
};

using Edits = std::vector<std::pair<std::string, std::string>>;

struct CaptureSetup {
  TempDir dir;
  std::string topic = unique("rgb");
  std::string name = "rgb_capture_it_" + std::to_string(getpid());
  std::filesystem::path report = dir.path / "report.json";
  std::filesystem::path config;

  explicit CaptureSetup(const Edits& edits = {}) {
    std::string s = read_text(kConfigDir + "/rgb_capture.yaml");
    s = replace_all(s, "../dds/evfuse_profiles.xml", kProfiles);
    s = replace_all(s, "topic: evfuse/rgb/image", "topic: " + topic);
    s = replace_all(s, "name: rgb_capture", "name: " + name);
    s = replace_all(s, "health_rate_hz: 1.0", "health_rate_hz: 4.0");
    s = replace_all(s, "address: 192.168.10.20", "address: 127.0.0.1");
    s = replace_all(s, "report_path: \"\"", "report_path: \"" + report.string() + "\"");
    for (const auto& [from, to] : edits) s = replace_all(s, from, to);
    config = dir.write("rgb_capture.yaml", s);
  }
  nlohmann::json read_report() const { return nlohmann::json::parse(read_text(report)); }
};

/// Receives images on the test topic and checks each against the expected pattern.
class Receiver {
 public:
  explicit Receiver(const std::string& topic) {
    auto part = dds::Participant::create({0, kProfiles, "evfuse_local", "it-rgb-consumer"});
    EXPECT_TRUE(part.ok());
    part_ = *part;
    auto sub = dds::Subscriber<msg::ImagePubSubType>::create(part_, topic, "sensor_reader");
    EXPECT_TRUE(sub.ok()) << (sub.ok() ? "" : sub.error().message);
    sub_.emplace(std::move(sub.value()));
    auto hs = dds::Subscriber<msg::ServiceHealthPubSubType>::create(part_, "evfuse/health",
                                                                    "health_reader");
    EXPECT_TRUE(hs.ok());
    health_.emplace(std::move(hs.value()));
  }

  /// Collects frames for `d`, comparing each with `expected(frame_id)`.
  void collect(Nanoseconds d, const std::function<const cv::Mat*(const msg::Image&)>& expected) {
    const auto end = SteadyClock::now() + d;
    while (SteadyClock::now() < end) {
      if (sub_->wait(milliseconds(20))) take(expected);
      take_health();
    }
  }

  std::vector<Frame> frames;
  std::vector<std::pair<std::string, std::string>> health;  // (state, detail) of the service

  void take_health() {
    auto b = health_->take(16);
    for (std::size_t i = 0; i < b->size(); ++i) {
      health.emplace_back((*b)[i].state().to_string(),
                          (*b)[i].service().to_string() + " " + (*b)[i].detail().to_string());
    }
  }

 private:
  void take(const std::function<const cv::Mat*(const msg::Image&)>& expected) {
    auto b = sub_->take(4);
    for (std::size_t i = 0; i < b->size(); ++i) {
      const msg::Image& m = (*b)[i];
      Frame f{m.header().seq(), m.header().stamp_ns(), m.source_frame_id(), SteadyClock::now()};
      const cv::Mat* want = expected(m);
      const std::size_t bytes = want != nullptr ? want->total() * want->elemSize() : 0;
      f.exact = want != nullptr && m.data_size() == bytes &&
                static_cast<int>(m.width()) == want->cols &&
                static_cast<int>(m.height()) == want->rows &&
                std::memcmp(m.data().data(), want->data, bytes) == 0;
      f.checksum_ok = m.checksum() == checksum64({m.data().data(), m.data_size()});
      if (b->still_valid(i)) frames.push_back(f);
    }
  }

  std::shared_ptr<dds::Participant> part_;
  std::optional<dds::Subscriber<msg::ImagePubSubType>> sub_;
  std::optional<dds::Subscriber<msg::ServiceHealthPubSubType>> health_;
};

const cv::Mat* expected_camera_frame(const msg::Image& m) {
  return &expected_patterns()[m.source_frame_id() % kPatterns];
}

double steady_rate(const std::vector<Frame>& frames, SteadyClock::time_point from,
                   SteadyClock::time_point to) {
  const auto n = std::count_if(frames.begin(), frames.end(), [&](const Frame& f) {
    return f.received >= from && f.received < to;
  });
  return static_cast<double>(n) / std::chrono::duration<double>(to - from).count();
}

void stop_service(Subprocess& p) {
  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(milliseconds(10000)), 0) << p.err();
}

TEST(RgbCapture, FakeGigECameraFramesArrivePixelExactAtFullRateAcrossTheIdWrap) {
  expected_patterns();
  FakeCamera camera("EVF-IT-1");
  ASSERT_TRUE(camera.running());
  CaptureSetup s(
      Edits{{"serial: \"\"", "serial: EVF-IT-1"}, {"packet_size: 0 ", "packet_size: 8192 "}});
  Receiver rx(s.topic);
  auto svc = start({service_binary("rgb_capture"), "--config", s.config.string()});
  rx.collect(std::chrono::seconds(9), expected_camera_frame);
  stop_service(svc);

  ASSERT_GT(rx.frames.size(), 100u) << svc.err();
  const std::string log = svc.err();
  const auto line = log.find("streaming from");
  ASSERT_NE(line, std::string::npos) << log;
  std::printf("%s\n", log.substr(line, log.find('\n', line) - line).c_str());
  EXPECT_NE(log.find("GainRaw=0", line), std::string::npos);  // Basler name on the fake camera
  EXPECT_NE(log.find("AcquisitionFrameRate=50", line), std::string::npos);  // SFNC name
  const auto first = rx.frames.front().received;
  const double fps =
      steady_rate(rx.frames, first + std::chrono::seconds(1), first + std::chrono::seconds(6));
  std::printf("received %zu frames, %.1f fps over 5 s\n", rx.frames.size(), fps);
  EXPECT_GE(fps, 45.0);
  bool wrapped = false;
  std::vector<double> spacing_ms;
  for (std::size_t i = 0; i < rx.frames.size(); ++i) {
    const Frame& f = rx.frames[i];
    EXPECT_TRUE(f.exact) << "frame id " << f.frame_id << " differs from its pattern";
    EXPECT_TRUE(f.checksum_ok) << "frame id " << f.frame_id;
    if (i == 0) continue;
    const Frame& p = rx.frames[i - 1];
    EXPECT_GT(f.stamp_ns, p.stamp_ns);
    if (p.frame_id == 65535 && f.frame_id == 1) wrapped = true;
    if (f.seq == p.seq + 1)
      spacing_ms.push_back(static_cast<double>(f.stamp_ns - p.stamp_ns) / 1e6);
  }
  // Stamps follow the camera clock: the fake camera frames every 20 ms (a starved fake camera
  // thread skips slots, hence the median).
  std::printf("median stamp spacing %.2f ms\n", quantile(spacing_ms, 0.5));
  EXPECT_NEAR(quantile(spacing_ms, 0.5), 20.0, 1.0);
  EXPECT_TRUE(wrapped) << "no 65535 -> 1 frame-id wrap was received";
  const auto r = s.read_report();
  EXPECT_GE(r["id_wraps"].get<int>(), 1);
  // A starved host (2 cores shared by the fake camera, the capture and this test) can drop GVSP
  // packets or whole frames: they are counted and never published.
  std::printf("report %s\n", r.dump().c_str());
  EXPECT_LE(r["incomplete"].get<double>() + r["lost_frames"].get<double>(),
            0.05 * r["frames"].get<double>());
  EXPECT_EQ(r["connects"], 1);
  EXPECT_EQ(r["frames"], r["published"]);
  const auto now_ns = to_wire_ns(CommonClock::now());
  EXPECT_NEAR(static_cast<double>(now_ns - rx.frames.back().stamp_ns) / 1e9, 0.0, 5.0);
}

TEST(RgbCapture, CameraStoppedAndRestartedMidStreamIsPickedUpAgain) {
  expected_patterns();
  CaptureSetup s;
  Receiver rx(s.topic);
  auto camera = std::make_unique<FakeCamera>("EVF-IT-2");
  auto svc = start({service_binary("rgb_capture"), "--config", s.config.string()});
  rx.collect(std::chrono::seconds(3), expected_camera_frame);
  const std::size_t before = rx.frames.size();
  ASSERT_GT(before, 50u) << svc.err();

  camera.reset();  // the camera disappears mid-stream
  const auto gone = SteadyClock::now();
  rx.collect(std::chrono::seconds(4), expected_camera_frame);
  EXPECT_TRUE(svc.running()) << svc.err();
  const std::size_t during = rx.frames.size() - before;
  EXPECT_LE(during, 2u) << "frames while the camera was gone";

  camera = std::make_unique<FakeCamera>("EVF-IT-2");
  const auto back = SteadyClock::now();
  rx.collect(std::chrono::seconds(6), expected_camera_frame);
  stop_service(svc);

  ASSERT_GT(rx.frames.size(), before + during + 50) << "capture did not resume";
  auto resumed = std::find_if(rx.frames.begin() + static_cast<long>(before + during),
                              rx.frames.end(), [&](const Frame& f) { return f.received > back; });
  ASSERT_NE(resumed, rx.frames.end());
  std::printf("camera gone for %.1f s; first frame %.2f s after it came back\n",
              std::chrono::duration<double>(back - gone).count(),
              std::chrono::duration<double>(resumed->received - back).count());
  EXPECT_LT(resumed->received - back, std::chrono::seconds(4));
  for (const Frame& f : rx.frames) EXPECT_TRUE(f.exact) << "frame id " << f.frame_id;
  for (std::size_t i = 1; i < rx.frames.size(); ++i) {
    EXPECT_GT(rx.frames[i].seq, rx.frames[i - 1].seq);  // one sequence across the reconnect
  }
  const auto r = s.read_report();
  EXPECT_EQ(r["connects"], 2);
  EXPECT_EQ(r["losses"], 1);
  const bool reported_degraded =
      std::any_of(rx.health.begin(), rx.health.end(), [&](const auto& h) {
        return h.first == "degraded" && h.second.rfind(s.name + " camera=", 0) == 0 &&
               h.second.find("camera=streaming") == std::string::npos;
      });
  EXPECT_TRUE(reported_degraded) << "no degraded health sample while the camera was gone";
  const bool reported_reconnect =
      std::any_of(rx.health.begin(), rx.health.end(), [&](const auto& h) {
        return h.first == "running" && h.second.find("reconnects=1") != std::string::npos;
      });
  EXPECT_TRUE(reported_reconnect);
}

TEST(RgbCapture, SoftwareTriggerPacesTheCamera) {
  expected_patterns();
  FakeCamera camera("EVF-IT-4");
  CaptureSetup s(
      Edits{{"trigger: off", "trigger: software"}, {"frame_rate_hz: 50", "frame_rate_hz: 20"}});
  Receiver rx(s.topic);
  auto svc = start({service_binary("rgb_capture"), "--config", s.config.string()});
  rx.collect(std::chrono::seconds(6), expected_camera_frame);
  stop_service(svc);
  ASSERT_GT(rx.frames.size(), 40u) << svc.err();
  const auto first = rx.frames.front().received;
  const double fps =
      steady_rate(rx.frames, first + std::chrono::seconds(1), first + std::chrono::seconds(4));
  std::printf("software trigger at 20 Hz: %.1f fps\n", fps);
  EXPECT_NEAR(fps, 20.0, 3.0);
  for (const Frame& f : rx.frames) EXPECT_TRUE(f.exact);
}

TEST(RgbCapture, MissingCameraAtStartIsAnErrorOrAWaitPerConfig) {
  {
    CaptureSetup s(Edits{{"on_missing_at_start: wait", "on_missing_at_start: error"}});
    const auto t0 = SteadyClock::now();
    auto svc = start({service_binary("rgb_capture"), "--config", s.config.string()});
    EXPECT_EQ(svc.wait(milliseconds(20000)), 3);
    std::printf("missing camera: exit 3 after %.1f s\n",
                std::chrono::duration<double>(SteadyClock::now() - t0).count());
    EXPECT_NE(svc.err().find("camera 127.0.0.1 not found"), std::string::npos) << svc.err();
  }
  CaptureSetup s;
  Receiver rx(s.topic);
  auto svc = start({service_binary("rgb_capture"), "--config", s.config.string()});
  rx.collect(std::chrono::seconds(2), expected_camera_frame);
  EXPECT_TRUE(rx.frames.empty());
  EXPECT_TRUE(svc.running()) << svc.err();
  FakeCamera camera("EVF-IT-3");
  rx.collect(std::chrono::seconds(6), expected_camera_frame);
  stop_service(svc);
  ASSERT_GT(rx.frames.size(), 20u);
  for (const Frame& f : rx.frames) EXPECT_TRUE(f.exact);
}

TEST(RgbCapture, ImageFolderReplaysAtCsvTimesPixelExact) {
  TempDir data;
  std::vector<cv::Mat> images;
  std::string csv = "frame,t_us\n";
  const std::int64_t t_us[] = {1000000, 1040000, 1060000, 1160000, 1200000};
  for (int i = 0; i < 5; ++i) {
    cv::Mat img(120, 160, CV_8UC3);
    cv::randu(img, 0, 255);
    const std::string name = "img" + std::to_string(i) + ".png";
    cv::imwrite((data.path / name).string(), img);
    images.push_back(img);
    csv += name + "," + std::to_string(t_us[i]) + "\n";
  }
  data.write("times.csv", csv);
  // A shared start: recording time 0 is replayed 2 s from now (whole milliseconds).
  const std::uint64_t start_ms = to_wire_ns(CommonClock::now()) / 1'000'000 + 2000;
  const std::string start_s =
      std::to_string(start_ms / 1000) + "." + std::to_string(1000 + start_ms % 1000).substr(1);
  CaptureSetup s(
      Edits{{"start_at_unix_s: 0", "start_at_unix_s: " + start_s},
            {"source: aravis", "source: files"},
            {"  path: \"\"", "  path: " + data.path.string()},
            {"timestamps_csv: \"\"", "timestamps_csv: " + (data.path / "times.csv").string()},
            {"wait_for_subscribers_s: 0", "wait_for_subscribers_s: 10"}});
  Receiver rx(s.topic);
  std::size_t next = 0;
  auto svc = start({service_binary("rgb_capture"), "--config", s.config.string()});
  rx.collect(std::chrono::seconds(5),
             [&](const msg::Image&) { return next < images.size() ? &images[next++] : nullptr; });
  EXPECT_EQ(svc.wait(milliseconds(5000)), 0) << svc.err();
  ASSERT_EQ(rx.frames.size(), 5u);
  // t_us[0] = 1 s after the shared start (a YAML double holds the start to ~0.2 us).
  EXPECT_NEAR(static_cast<double>(rx.frames[0].stamp_ns),
              static_cast<double>(start_ms * 1'000'000 + 1'000'000'000), 1000.0);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_TRUE(rx.frames[i].exact) << i;
    EXPECT_EQ(rx.frames[i].seq, i);
    EXPECT_EQ(rx.frames[i].stamp_ns - rx.frames[0].stamp_ns,
              static_cast<std::uint64_t>((t_us[i] - t_us[0]) * 1000));
  }
  EXPECT_EQ(s.read_report()["published"], 5);
}

TEST(RgbCapture, UndistortionInTheCaptureMatchesTheOfflineUndistorter) {
  TempDir data;
  cv::Mat img(240, 320, CV_8UC3);
  cv::randu(img, 0, 255);
  cv::imwrite((data.path / "a.png").string(), img);
  vision::IntrinsicsResult k;
  k.image_size = {320, 240};
  k.camera_matrix = cv::Matx33d(300, 0, 161, 0, 300, 119, 0, 0, 1);
  k.distortion = {-0.3, 0.1, 0.001, -0.002, 0};
  ASSERT_TRUE(vision::write_intrinsics_yaml((data.path / "k.yaml").string(), k));
  cv::Mat want;
  vision::Undistorter(k).process(img, want);
  ASSERT_GT(cv::norm(want, img, cv::NORM_L1), 0.0);  // the distortion changes the image
  CaptureSetup s(Edits{{"source: aravis", "source: files"},
                       {"  path: \"\"", "  path: " + data.path.string()},
                       {"fps: 0", "fps: 10"},
                       {"undistort: \"\"", "undistort: " + (data.path / "k.yaml").string()},
                       {"wait_for_subscribers_s: 0", "wait_for_subscribers_s: 10"}});
  Receiver rx(s.topic);
  auto svc = start({service_binary("rgb_capture"), "--config", s.config.string()});
  rx.collect(std::chrono::seconds(2), [&](const msg::Image&) { return &want; });
  EXPECT_EQ(svc.wait(milliseconds(5000)), 0) << svc.err();
  ASSERT_EQ(rx.frames.size(), 1u);
  EXPECT_TRUE(rx.frames[0].exact);
}

TEST(RgbCapture, VideoFileReplaysEveryFramePixelExact) {
  const std::string vtest = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
  if (!std::filesystem::exists(vtest))
    GTEST_SKIP() << vtest << " missing: apt-get install opencv-doc";
  TempDir data;
  const auto clip = data.path / "clip.avi";
  {
    cv::VideoCapture in(vtest);
    cv::VideoWriter out(clip.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, {768, 576});
    ASSERT_TRUE(out.isOpened());
    cv::Mat f;
    for (int i = 0; i < 20 && in.read(f); ++i) out.write(f);
  }
  std::vector<cv::Mat> decoded;
  cv::VideoCapture again(clip.string());
  for (cv::Mat f; again.read(f);) decoded.push_back(f.clone());
  ASSERT_EQ(decoded.size(), 20u);
  CaptureSetup s(Edits{{"source: aravis", "source: files"},
                       {"  path: \"\"", "  path: " + clip.string()},
                       {"wait_for_subscribers_s: 0", "wait_for_subscribers_s: 10"}});
  Receiver rx(s.topic);
  std::size_t next = 0;
  auto svc = start({service_binary("rgb_capture"), "--config", s.config.string()});
  rx.collect(std::chrono::seconds(3),
             [&](const msg::Image&) { return next < decoded.size() ? &decoded[next++] : nullptr; });
  EXPECT_EQ(svc.wait(milliseconds(5000)), 0) << svc.err();
  ASSERT_EQ(rx.frames.size(), 20u);
  for (std::size_t i = 0; i < rx.frames.size(); ++i) {
    EXPECT_TRUE(rx.frames[i].exact) << i;
    EXPECT_EQ(rx.frames[i].stamp_ns - rx.frames[0].stamp_ns, i * 40'000'000ull);  // 25 fps
  }
}

TEST(RgbCapture, BadConfigNamesTheKey) {
  CaptureSetup s(Edits{{"pixel_format: BayerRG8", "pixel_format: BayerRG12"}});
  auto svc = start({service_binary("rgb_capture"), "--config", s.config.string()});
  EXPECT_EQ(svc.wait(milliseconds(5000)), 2);
  EXPECT_NE(svc.err().find("key 'camera.pixel_format': expected Mono8, BayerRG8"),
            std::string::npos)
      << svc.err();
  CaptureSetup t(Edits{{"trigger: off", "trigger: sometimes"}});
  auto svc2 = start({service_binary("rgb_capture"), "--config", t.config.string()});
  EXPECT_EQ(svc2.wait(milliseconds(5000)), 2);
  EXPECT_NE(svc2.err().find("key 'camera.trigger'"), std::string::npos) << svc2.err();
}

}  // namespace
}  // namespace evfuse::it
