// The motion service as a separate process over DDS: this test publishes frames of OpenCV's
// vtest.avi (768x576, fixed camera, people walking) as BGR8 Images, one at a time, waiting for
// each mask before sending the next frame, so the run is deterministic on any machine.
//
// (a) every mask (and raw difference) equals, pixel for pixel, the offline MotionPipeline with
//     the same YAML on the same frames; stamps, sequence numbers, ids and checksums are right.
// (b) the masks cover the walking people. Reference for "where the people are": the temporal
//     median of every 8th frame of the whole video (~100 frames: nobody stands still for long,
//     so it is a clean background, checked by eye in bg.png), then |blur(I_t) - blur(bg)| > 30
//     opened with a 5x5 ellipse. A person is a reference blob of >= 300 px; it is "covered" when
//     >= 50% of its pixels lie within 5 px of the mask. Set EVFUSE_MOTION_PNG_DIR to write the
//     background and overlays (reference contours green, mask red) to look at.
// (c) camera shake: every frame translated by its own random sub-pixel shift in [-4, 4] px. The
//     stabilised service flags ~no static background while the people stay covered; the same
//     pipeline without stabilisation (offline) flags a large part of the background.
#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "evfuse/config/document.hpp"
#include "evfuse/core/checksum.hpp"
#include "evfuse/dds/publisher.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/msg/ImagePubSubTypes.h"
#include "evfuse/vision/config.hpp"
#include "helpers.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;
namespace vis = vision;

const std::string kVideo = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
constexpr std::size_t kFirst = 100;  // frames kFirst .. kFirst + kCount - 1 are published
constexpr std::size_t kCount = 150;
constexpr std::size_t kWarmup = 2;  // masks not scored: the first has no previous frame
constexpr std::uint32_t kSensorId = 7;

struct Video {
  std::vector<cv::Mat> bgr;
  cv::Mat background;  // grey temporal median
};

bool complete(const Video& v) { return v.bgr.size() >= kFirst + kCount; }
const std::string kNeedVideo = "needs 250 frames of " + kVideo + " (Debian: opencv-doc)";

const Video& video() {
  static const Video v = [] {
    Video out;
    cv::VideoCapture cap(kVideo);
    std::vector<cv::Mat> gray;
    cv::Mat f;
    while (cap.isOpened() && cap.read(f)) {
      out.bgr.push_back(f.clone());
      cv::Mat g;
      cv::cvtColor(f, g, cv::COLOR_BGR2GRAY);
      gray.push_back(g);
    }
    if (!complete(out)) return out;
    out.background.create(gray[0].size(), CV_8UC1);
    std::vector<std::uint8_t> s;
    for (int y = 0; y < out.background.rows; ++y) {
      for (int x = 0; x < out.background.cols; ++x) {
        s.clear();
        for (std::size_t i = 0; i < gray.size(); i += 8)
          s.push_back(gray[i].at<std::uint8_t>(y, x));
        std::nth_element(s.begin(), s.begin() + static_cast<long>(s.size() / 2), s.end());
        out.background.at<std::uint8_t>(y, x) = s[s.size() / 2];
      }
    }
    return out;
  }();
  return v;
}

cv::Mat people(const Video& v, std::size_t t) {
  cv::Mat g;
  cv::cvtColor(v.bgr[t], g, cv::COLOR_BGR2GRAY);
  cv::Mat a;
  cv::Mat b;
  cv::GaussianBlur(g, a, {5, 5}, 0);
  cv::GaussianBlur(v.background, b, {5, 5}, 0);
  cv::Mat d;
  cv::absdiff(a, b, d);
  cv::Mat m = d > 30;
  cv::morphologyEx(m, m, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  return m;
}

cv::Mat shift(const cv::Mat& img, cv::Point2d d, int interp) {
  cv::Mat out;
  cv::warpAffine(img, out, cv::Mat(cv::Matx23d(1, 0, d.x, 0, 1, d.y)), img.size(), interp,
                 cv::BORDER_REPLICATE);
  return out;
}

/// @brief Per-frame camera shake: a random sub-pixel translation in [-4, 4] px on both axes.
std::vector<cv::Point2d> shake(std::size_t n, bool on) {
  std::vector<cv::Point2d> d(n, {0, 0});
  cv::RNG rng(7);
  for (auto& p : d) {
    if (on) p = {rng.uniform(-4.0, 4.0), rng.uniform(-4.0, 4.0)};
  }
  return d;
}

// ---- scoring -------------------------------------------------------------------------------

struct Score {
  double background_flagged = 0;  ///< fraction of static-background pixels in the mask
  double precision = 0;           ///< fraction of mask pixels within 5 px of a person (t, t-1)
  double mean_cover = 0;          ///< mean fraction of a person's pixels within 5 px of the mask
  double covered = 0;             ///< fraction of people with >= 50% of pixels within 5 px
  int frames = 0;
  int people = 0;
};

class Scorer {
 public:
  void add(const cv::Mat& mask, const cv::Mat& ref_t, const cv::Mat& ref_t1) {
    const cv::Mat near_people = dilated(ref_t | ref_t1, 15);
    cv::Mat inner(mask.size(), CV_8UC1, cv::Scalar(0));
    inner(cv::Rect(8, 8, mask.cols - 16, mask.rows - 16)).setTo(255);  // shifted borders
    const cv::Mat background = ~near_people & inner;
    bg_ += cv::countNonZero(mask & background) / static_cast<double>(cv::countNonZero(background));
    const int n = cv::countNonZero(mask);
    prec_ += n == 0 ? 1.0 : cv::countNonZero(mask & dilated(ref_t | ref_t1, 11)) / double(n);
    const cv::Mat near_mask = dilated(mask, 11);
    cv::Mat labels;
    cv::Mat stats;
    cv::Mat centroids;
    const int count = cv::connectedComponentsWithStats(ref_t, labels, stats, centroids, 8, CV_32S);
    for (int i = 1; i < count; ++i) {
      const int area = stats.at<int>(i, cv::CC_STAT_AREA);
      if (area < 300) continue;
      const double c = cv::countNonZero((labels == i) & near_mask) / static_cast<double>(area);
      ++s_.people;
      cover_ += c;
      if (c >= 0.5) ++covered_;
    }
    ++s_.frames;
  }
  Score result() const {
    Score s = s_;
    s.background_flagged = bg_ / s.frames;
    s.precision = prec_ / s.frames;
    s.mean_cover = cover_ / s.people;
    s.covered = covered_ / static_cast<double>(s.people);
    return s;
  }

 private:
  static cv::Mat dilated(const cv::Mat& m, int k) {
    cv::Mat out;
    cv::dilate(m, out, cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k}));
    return out;
  }
  Score s_;
  double bg_ = 0, prec_ = 0, cover_ = 0;
  int covered_ = 0;
};

void write_pngs(const Video& v, const std::vector<cv::Mat>& frames,
                const std::vector<cv::Mat>& masks, const std::vector<cv::Point2d>& d,
                const std::string& tag) {
  const char* dir = std::getenv("EVFUSE_MOTION_PNG_DIR");
  if (dir == nullptr || *dir == 0) return;
  cv::imwrite(std::string(dir) + "/background.png", v.background);
  for (std::size_t i = 20; i < frames.size(); i += 40) {
    cv::Mat out = frames[i].clone();
    out.setTo(cv::Scalar(0, 0, 255), masks[i]);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(shift(people(v, kFirst + i), d[i], cv::INTER_NEAREST), contours,
                     cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(out, contours, -1, cv::Scalar(0, 255, 0), 1);
    cv::imwrite(std::string(dir) + "/" + tag + "_" + std::to_string(kFirst + i) + ".png", out);
  }
}

// ---- the service ---------------------------------------------------------------------------

std::string replace_once(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  if (pos == std::string::npos) {
    ADD_FAILURE() << "deploy/config/motion.yaml has no '" << from << "'";
    return s;
  }
  return s.replace(pos, from.size(), to);
}

struct MotionSetup {
  TempDir dir;
  std::string image_topic = unique("rgb/image");
  std::string mask_topic = unique("rgb/motion");
  std::string difference_topic = unique("rgb/motion_difference");
  std::filesystem::path config, report;

  explicit MotionSetup(bool skip_stale = true) {
    report = dir.path / "report.json";
    std::string t = read_text(kConfigDir + "/motion.yaml");
    t = replace_once(t, "../dds/evfuse_profiles.xml", kProfiles);
    t = replace_once(t, "image_topic: evfuse/rgb/image", "image_topic: " + image_topic);
    t = replace_once(t, "mask_topic: evfuse/rgb/motion", "mask_topic: " + mask_topic);
    t = replace_once(t, "difference_topic: \"\"", "difference_topic: " + difference_topic);
    t = replace_once(t, "width: 1920", "width: 768");
    t = replace_once(t, "height: 1200", "height: 576");
    t = replace_once(t, "sensor_id: 0", "sensor_id: " + std::to_string(kSensorId));
    if (!skip_stale) t = replace_once(t, "skip_stale: true", "skip_stale: false");
    t = replace_once(t, "report_path: \"\"", "report_path: \"" + report.string() + "\"");
    config = dir.write("motion.yaml", t);
  }

  vis::MotionPipeline::Params params() const {
    auto doc = config::Document::open(config);
    EXPECT_TRUE(doc.ok());
    return vis::motion_from_yaml(doc->root().section("motion"));
  }
};

/// @brief One image the test sends; a mask is expected back only for acceptable ones.
struct Input {
  cv::Mat image;
  std::uint32_t encoding = EVFUSE_ENCODING_BGR8;
  std::uint64_t seq = 0;
  bool expect_mask = true;
};

struct Mask {
  msg::SampleHeader header;
  std::uint32_t source_frame_id = 0;
  bool checksum_ok = false;
  cv::Mat image;
};

struct ServiceRun {
  std::vector<Mask> masks, differences;
  nlohmann::json report;
};

using ImagePub = dds::Publisher<msg::ImagePubSubType>;
using ImageSub = dds::Subscriber<msg::ImagePubSubType>;

void send(ImagePub& pub, const Input& in, Timestamp stamp, std::uint32_t frame_id) {
  auto loan = pub.loan();
  ASSERT_TRUE(loan.has_value());
  msg::Image& m = **loan;
  const auto row = static_cast<std::uint32_t>(in.image.cols * in.image.channels());
  m.header().stamp_ns(to_wire_ns(stamp));
  m.header().seq(in.seq);
  m.header().sensor_id(1);
  m.header().reserved(0);
  m.sensor_t_us(0);
  m.width(static_cast<std::uint32_t>(in.image.cols));
  m.height(static_cast<std::uint32_t>(in.image.rows));
  m.step(row);
  m.encoding(in.encoding);
  m.data_size(row * static_cast<std::uint32_t>(in.image.rows));
  m.source_frame_id(frame_id);
  for (int r = 0; r < in.image.rows; ++r) {
    std::memcpy(m.data().data() + static_cast<std::size_t>(r) * row, in.image.ptr(r), row);
  }
  m.checksum(checksum64({m.data().data(), m.data_size()}));
  ASSERT_TRUE(pub.publish(std::move(*loan)));
}

void receive(ImageSub& sub, std::vector<Mask>& out) {
  auto b = sub.take(8);
  for (std::size_t i = 0; i < b->size(); ++i) {
    const msg::Image& m = (*b)[i];
    Mask k{m.header(), m.source_frame_id(),
           m.checksum() == checksum64({m.data().data(), m.data_size()}),
           cv::Mat(static_cast<int>(m.height()), static_cast<int>(m.width()), CV_8UC1,
                   const_cast<std::uint8_t*>(m.data().data()), m.step())
               .clone()};
    EXPECT_EQ(m.encoding(), EVFUSE_ENCODING_MONO8);
    if (b->still_valid(i)) out.push_back(std::move(k));
  }
}

bool wait_for(const std::function<bool()>& done, milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(milliseconds(2));
  }
  return true;
}

ServiceRun run_service(const MotionSetup& s, const std::vector<Input>& inputs) {
  ServiceRun run;
  auto part = dds::Participant::create({0, kProfiles, "evfuse_local", "it-motion"});
  EXPECT_TRUE(part.ok());
  auto pub = ImagePub::create(*part, s.image_topic, "sensor_writer");
  auto masks = ImageSub::create(*part, s.mask_topic, "sensor_reader");
  auto diffs = ImageSub::create(*part, s.difference_topic, "sensor_reader");
  EXPECT_TRUE(pub.ok() && masks.ok() && diffs.ok());
  auto svc = start({service_binary("motion"), "--config", s.config.string()});
  const bool matched =
      wait_for([&] { return pub->matched() > 0 && masks->matched() > 0 && diffs->matched() > 0; },
               milliseconds(15000));
  EXPECT_TRUE(matched) << svc.err();
  std::this_thread::sleep_for(milliseconds(300));  // let the service's reader match back
  std::size_t expected = 0;
  for (std::size_t i = 0; matched && i < inputs.size(); ++i) {
    send(*pub, inputs[i], CommonClock::now(), static_cast<std::uint32_t>(1000 + i));
    if (!inputs[i].expect_mask) continue;
    ++expected;
    const bool got = wait_for(
        [&] {
          receive(*masks, run.masks);
          receive(*diffs, run.differences);
          return run.masks.size() >= expected && run.differences.size() >= expected;
        },
        milliseconds(10000));
    if (!got) {
      ADD_FAILURE() << "no mask for input " << i << "\n" << svc.err();
      break;
    }
  }
  svc.signal(SIGTERM);
  EXPECT_EQ(svc.wait(milliseconds(10000)), 0) << svc.err();
  if (std::filesystem::exists(s.report)) run.report = nlohmann::json::parse(read_text(s.report));
  return run;
}

/// @brief The service's masks and differences must equal the offline pipeline's on `frames`.
void expect_identical_to_offline(const MotionSetup& s, const ServiceRun& r,
                                 const std::vector<cv::Mat>& frames,
                                 std::vector<cv::Mat>& offline_masks) {
  vis::MotionPipeline offline(s.params());
  ASSERT_EQ(r.masks.size(), frames.size());
  ASSERT_EQ(r.differences.size(), frames.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const vis::MotionResult& o = offline.process(frames[i]);
    const Mask& m = r.masks[i];
    ASSERT_EQ(m.image.size(), o.mask.size());
    if (cv::countNonZero(m.image != o.mask) != 0 ||
        cv::countNonZero(r.differences[i].image != o.difference) != 0) {
      ++differing;
    }
    EXPECT_EQ(m.header.seq(), i);
    EXPECT_EQ(m.header.sensor_id(), kSensorId);
    EXPECT_EQ(m.source_frame_id, 1000 + i);
    EXPECT_EQ(r.differences[i].header.stamp_ns(), m.header.stamp_ns());
    EXPECT_TRUE(m.checksum_ok && r.differences[i].checksum_ok) << "mask " << i;
    if (i > 0) {
      EXPECT_GT(m.header.stamp_ns(), r.masks[i - 1].header.stamp_ns());
    }
    offline_masks.push_back(o.mask.clone());
  }
  EXPECT_EQ(differing, 0U) << "masks that differ from the offline pipeline";
}

void expect_clean_report(const ServiceRun& r, std::size_t frames) {
  ASSERT_FALSE(r.report.is_null()) << "no report";
  EXPECT_EQ(r.report["frames_in"], frames);
  EXPECT_EQ(r.report["masks_out"], frames);
  EXPECT_EQ(r.report["difference_masks_out"], frames);
  EXPECT_EQ(r.report["warmup_masks"], 1);
  EXPECT_EQ(r.report["sequence_gaps"], 0);
  EXPECT_EQ(r.report["skipped_stale"], 0);
  EXPECT_EQ(r.report["overwritten"], 0);
  EXPECT_EQ(r.report["rejected_encoding"], 0);
  EXPECT_EQ(r.report["rejected_size"], 0);
  EXPECT_EQ(r.report["loan_failures"], 0);
}

struct Outcome {
  Score service;       ///< the service's (stabilised) masks
  Score unstabilised;  ///< the same frames, offline, motion.stabilise = false
};

Outcome run_vtest(bool shaken) {
  const Video& v = video();
  const std::vector<cv::Point2d> d = shake(kCount, shaken);
  std::vector<cv::Mat> frames;
  std::vector<Input> inputs;
  for (std::size_t i = 0; i < kCount; ++i) {
    frames.push_back(shaken ? shift(v.bgr[kFirst + i], d[i], cv::INTER_LINEAR) : v.bgr[kFirst + i]);
    inputs.push_back({frames.back(), EVFUSE_ENCODING_BGR8, i, true});
  }
  MotionSetup s;
  const ServiceRun r = run_service(s, inputs);
  std::vector<cv::Mat> offline;
  expect_identical_to_offline(s, r, frames, offline);
  expect_clean_report(r, kCount);
  auto raw_params = s.params();
  raw_params.stabilise = false;
  vis::MotionPipeline raw(raw_params);
  Scorer service;
  Scorer unstabilised;
  for (std::size_t i = 0; i < kCount && i < r.masks.size(); ++i) {
    const vis::MotionResult& u = raw.process(frames[i]);
    if (i < kWarmup) continue;
    const cv::Mat ref_t = shift(people(v, kFirst + i), d[i], cv::INTER_NEAREST);
    const cv::Mat ref_t1 = shift(people(v, kFirst + i - 1), d[i], cv::INTER_NEAREST);
    service.add(r.masks[i].image, ref_t, ref_t1);
    unstabilised.add(u.mask, ref_t, ref_t1);
  }
  std::vector<cv::Mat> received;
  for (const Mask& m : r.masks) received.push_back(m.image);
  if (received.size() == kCount) write_pngs(v, frames, received, d, shaken ? "shaken" : "still");
  return {service.result(), unstabilised.result()};
}

void print(const char* tag, const Score& s) {
  std::printf(
      "[motion %s] frames=%d people/frame=%.1f background_flagged=%.5f precision=%.3f "
      "mean_cover=%.3f covered=%.3f\n",
      tag, s.frames, s.people / static_cast<double>(s.frames), s.background_flagged, s.precision,
      s.mean_cover, s.covered);
}

TEST(MotionService, VtestMasksMatchOfflineAndCoverTheWalkingPeople) {
  if (!complete(video())) GTEST_SKIP() << kNeedVideo;
  const Outcome o = run_vtest(false);
  print("still service", o.service);
  // Measured: background 0.0001, precision 0.99, mean cover 0.83, covered 0.88.
  EXPECT_GT(o.service.people, 5 * o.service.frames);  // ~6 people per frame in view
  EXPECT_LT(o.service.background_flagged, 0.001);
  EXPECT_GT(o.service.precision, 0.95);
  EXPECT_GT(o.service.mean_cover, 0.70);
  EXPECT_GT(o.service.covered, 0.80);
}

TEST(MotionService, CameraShakeIsNotMotionButPeopleStillAre) {
  if (!complete(video())) GTEST_SKIP() << kNeedVideo;
  const Outcome o = run_vtest(true);
  print("shaken service (stabilised)", o.service);
  print("shaken offline unstabilised", o.unstabilised);
  // Measured: stabilised background 0.0003 vs 0.09 unstabilised; people covered 0.90.
  EXPECT_LT(o.service.background_flagged, 0.001);
  EXPECT_GT(o.unstabilised.background_flagged, 0.03);
  EXPECT_GT(o.unstabilised.background_flagged, 20 * o.service.background_flagged);
  EXPECT_GT(o.service.precision, 0.95);
  EXPECT_LT(o.unstabilised.precision, 0.5);
  EXPECT_GT(o.service.mean_cover, 0.70);
  EXPECT_GT(o.service.covered, 0.80);
}

TEST(MotionService, RejectsOtherEncodingsAndSizesAndCountsGaps) {
  std::vector<cv::Mat> f(3);
  cv::VideoCapture cap(kVideo);
  for (cv::Mat& m : f) {
    if (!cap.isOpened() || !cap.read(m)) GTEST_SKIP() << "needs " << kVideo << " (opencv-doc)";
  }
  const cv::Mat& f0 = f[0];
  const cv::Mat& f1 = f[1];
  const cv::Mat& f2 = f[2];
  cv::Mat gray0;
  cv::cvtColor(f0, gray0, cv::COLOR_BGR2GRAY);
  cv::Mat small;
  cv::resize(gray0, small, {640, 480});
  const std::vector<Input> inputs = {
      {f0, EVFUSE_ENCODING_BGR8, 0, true},
      {gray0, EVFUSE_ENCODING_BAYER_RG8, 1, false},  // encoding not accepted
      {small, EVFUSE_ENCODING_MONO8, 2, false},      // wrong size
      {f1, EVFUSE_ENCODING_BGR8, 3, true},
      {f2, EVFUSE_ENCODING_BGR8, 10, true},  // seq 4..9 never arrive
  };
  MotionSetup s(false);  // every image examined in order, even when sent back to back
  const ServiceRun r = run_service(s, inputs);
  ASSERT_EQ(r.masks.size(), 3U);
  vis::MotionPipeline offline(s.params());
  for (std::size_t i = 0; i < 3; ++i) {
    const vis::MotionResult& o = offline.process(f[i]);
    EXPECT_EQ(cv::countNonZero(r.masks[i].image != o.mask), 0) << "mask " << i;
  }
  EXPECT_GT(cv::countNonZero(r.masks[1].image), 1000);  // f1 was differenced against f0
  ASSERT_FALSE(r.report.is_null());
  EXPECT_EQ(r.report["frames_in"], 5);
  EXPECT_EQ(r.report["masks_out"], 3);
  EXPECT_EQ(r.report["rejected_encoding"], 1);
  EXPECT_EQ(r.report["rejected_size"], 1);
  EXPECT_EQ(r.report["rejected_malformed"], 0);
  EXPECT_EQ(r.report["sequence_gaps"], 6);
  EXPECT_EQ(r.report["skipped_stale"], 0);
  EXPECT_EQ(r.report["warmup_masks"], 1);
}

// A service that falls behind (here: stopped with SIGSTOP while 4 images arrive) processes only
// the newest waiting image; the others count as skipped. However the waiting images are split
// into batches, every mask must equal the offline pipeline fed exactly the processed frames, and
// the newest image always gets its mask.
TEST(MotionService, SkipsStaleImagesWhenBehind) {
  std::vector<cv::Mat> f(5);
  cv::VideoCapture cap(kVideo);
  for (cv::Mat& m : f) {
    if (!cap.isOpened() || !cap.read(m)) GTEST_SKIP() << "needs " << kVideo << " (opencv-doc)";
  }
  MotionSetup s;
  auto part = dds::Participant::create({0, kProfiles, "evfuse_local", "it-motion-stale"});
  ASSERT_TRUE(part.ok());
  auto pub = ImagePub::create(*part, s.image_topic, "sensor_writer");
  auto masks = ImageSub::create(*part, s.mask_topic, "sensor_reader");
  ASSERT_TRUE(pub.ok() && masks.ok());
  auto svc = start({service_binary("motion"), "--config", s.config.string()});
  ASSERT_TRUE(
      wait_for([&] { return pub->matched() > 0 && masks->matched() > 0; }, milliseconds(15000)))
      << svc.err();
  std::this_thread::sleep_for(milliseconds(300));
  std::vector<Mask> got;
  std::vector<std::uint64_t> stamps;
  auto send_frame = [&](std::size_t i) {
    stamps.push_back(to_wire_ns(CommonClock::now()));
    send(*pub, {f[i], EVFUSE_ENCODING_BGR8, i, true}, from_wire_ns(stamps.back()),
         static_cast<std::uint32_t>(i));
  };
  send_frame(0);
  ASSERT_TRUE(wait_for([&] { return receive(*masks, got), !got.empty(); }, milliseconds(10000)));
  svc.signal(SIGSTOP);
  for (std::size_t i = 1; i < f.size(); ++i) send_frame(i);
  std::this_thread::sleep_for(milliseconds(300));
  svc.signal(SIGCONT);
  const bool newest = wait_for(
      [&] {
        receive(*masks, got);
        return !got.empty() && got.back().header.stamp_ns() == stamps.back();
      },
      milliseconds(10000));
  EXPECT_TRUE(newest) << "no mask for the newest image";
  std::this_thread::sleep_for(milliseconds(200));
  receive(*masks, got);
  svc.signal(SIGTERM);
  ASSERT_EQ(svc.wait(milliseconds(10000)), 0) << svc.err();
  const auto report = nlohmann::json::parse(read_text(s.report));

  vis::MotionPipeline offline(s.params());
  std::size_t next = 0;
  for (const Mask& m : got) {
    const auto it =
        std::find(stamps.begin() + static_cast<long>(next), stamps.end(), m.header.stamp_ns());
    ASSERT_NE(it, stamps.end()) << "mask with an unknown or out-of-order stamp";
    next = static_cast<std::size_t>(it - stamps.begin()) + 1;
    const vis::MotionResult& o = offline.process(f[next - 1]);
    EXPECT_EQ(cv::countNonZero(m.image != o.mask), 0) << "mask of frame " << next - 1;
    EXPECT_EQ(m.source_frame_id, next - 1);
  }
  std::printf("[motion stale] 4 images while stopped: %zu processed, %d skipped\n", got.size() - 1,
              report["skipped_stale"].get<int>());
  EXPECT_EQ(report["frames_in"], 5);
  EXPECT_EQ(report["masks_out"].get<std::size_t>(), got.size());
  EXPECT_EQ(report["skipped_stale"].get<std::size_t>() + got.size(), 5U);
  EXPECT_EQ(report["sequence_gaps"], 0);
  EXPECT_EQ(report["overwritten"], 0);
}

// `evfuse bench motion --json`: structure only (speed is not asserted in tests).
TEST(MotionBench, JsonReportsEveryStageAgainstTheBaseline) {
  if (!std::filesystem::exists(kVideo)) GTEST_SKIP() << "missing " << kVideo << " (opencv-doc)";
  auto p = start({kEvfuse, "bench", "motion", "--json", "--frames", "3", "--repeat", "1", "--width",
                  "320", "--height", "200"});
  ASSERT_EQ(p.wait(milliseconds(60000)), 0) << p.err();
  const auto j = nlohmann::json::parse(p.out());
  EXPECT_EQ(j["width"], 320);
  EXPECT_EQ(j["height"], 200);
  EXPECT_EQ(j["timed_frames_per_stage"], 3);
  EXPECT_EQ(j["opencv_threads"], 1);
  EXPECT_EQ(j["yaml"]["camera_motion_scale"], 0.25);
  for (const char* stage :
       {"baseline", "bgr_to_gray", "two_frame", "three_frame", "knn_scale_1", "knn_default",
        "flow_scale_1", "flow_scale_0.5", "flow_default", "pipeline_default"}) {
    ASSERT_TRUE(j["stages"].contains(stage)) << stage;
    const auto& s = j["stages"][stage];
    EXPECT_GT(s["median_ms"].get<double>(), 0) << stage;
    EXPECT_GE(s["p90_ms"].get<double>(), s["median_ms"].get<double>()) << stage;
    EXPECT_GT(s["ratio_to_baseline"].get<double>(), 0) << stage;
  }
  EXPECT_DOUBLE_EQ(j["stages"]["baseline"]["ratio_to_baseline"].get<double>(), 1.0);
  EXPECT_TRUE(j["two_frame_goal_met"].is_boolean());
}

TEST(MotionBench, BadConfigAndVideoAreClearErrors) {
  TempDir dir;
  std::string t = read_text(kConfigDir + "/motion.yaml");
  t.replace(t.find("scale: 0.25"), 11, "scale: 2.0");
  const auto cfg = dir.write("motion.yaml", t);
  auto p = start({kEvfuse, "bench", "motion", "--config", cfg.string()});
  EXPECT_EQ(p.wait(milliseconds(30000)), 2);
  EXPECT_NE(p.err().find(cfg.string() + ":"), std::string::npos) << p.err();
  EXPECT_NE(p.err().find("key 'motion.camera_motion.scale': expected a value in [0, 1], got 2"),
            std::string::npos)
      << p.err();
  auto q = start({kEvfuse, "bench", "motion", "--video", (dir.path / "none.avi").string()});
  EXPECT_EQ(q.wait(milliseconds(30000)), 1);
  EXPECT_NE(q.err().find("none.avi: cannot open the video"), std::string::npos) << q.err();
}

}  // namespace
}  // namespace evfuse::it
