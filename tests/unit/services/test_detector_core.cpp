// DetectorCore (services/detector): the newest-frame rule (older waiting images are stale,
// never queued; overwritten and rejected ones counted), header and source propagation, the
// detection cap, backend errors, and the stage-time percentiles of the health detail.

#include <gtest/gtest.h>

#include <stdexcept>

#include "detector/detector_core.hpp"

namespace evfuse::detector {
namespace {

/// @brief A backend that returns what the test sets and records what it was given.
class FakeBackend : public detect::Backend {
 public:
  struct Script {
    std::vector<Detection> detections;
    detect::StageTimes times;
    bool fail = false;
    int calls = 0;
    cv::Mat last;
  };
  explicit FakeBackend(Script& s, std::string description = "onnx /opt/models/rgb.onnx yolov8")
      : s_(s), description_(std::move(description)) {}
  std::vector<Detection> detect(const cv::Mat& image) override {
    ++s_.calls;
    s_.last = image.clone();
    if (s_.fail) throw std::runtime_error("forward pass failed");
    return s_.detections;
  }
  const detect::StageTimes& times() const override { return s_.times; }
  const detect::ClassMap& classes() const override { return classes_; }
  std::string describe() const override { return description_; }

 private:
  Script& s_;
  std::string description_;
  detect::ClassMap classes_{{"PEDESTRIAN", "CAR"}};
};

/// @brief Images as a reader would hand them over: header, pixels, and whether the writer
/// overwrote them while they were read.
struct FakeImage {
  FrameHeader header;
  cv::Mat pixels;
  bool overwritten = false;
  bool usable = true;
};

class FakeBatch : public FrameBatch {
 public:
  explicit FakeBatch(std::vector<FakeImage> images) : images_(std::move(images)) {}
  std::size_t size() const override { return images_.size(); }
  FrameHeader header(std::size_t i) const override { return images_[i].header; }
  bool copy(std::size_t i, cv::Mat& out) override {
    ++copies;
    copied.push_back(i);
    if (!images_[i].usable) return false;
    images_[i].pixels.copyTo(out);
    return true;
  }
  bool still_valid(std::size_t i) override { return !images_[i].overwritten; }
  int copies = 0;
  std::vector<std::size_t> copied;

 private:
  std::vector<FakeImage> images_;
};

FakeImage image(std::uint64_t seq, std::uint8_t value = 0) {
  return {
      {Timestamp{Nanoseconds{1'000'000'000 + static_cast<std::int64_t>(seq) * 40'000'000}}, seq, 3},
      cv::Mat(6, 8, CV_8UC3, cv::Scalar(value, value, value))};
}

TEST(DetectorCore, RunsOnTheNewestImageOnlyAndCountsTheOthersStale) {
  FakeBackend::Script s;
  DetectorCore core(std::make_unique<FakeBackend>(s), kSourceRgb, 16);
  FakeBatch batch({image(10, 1), image(11, 2), image(12, 3)});
  cv::Mat frame;
  const TakeResult r = core.take_newest(batch, frame);
  ASSERT_TRUE(r.frame.has_value());
  EXPECT_EQ(r.frame->seq, 12U);
  EXPECT_EQ(r.stale, 2U);
  EXPECT_EQ(r.overwritten, 0U);
  EXPECT_FALSE(r.rejected);
  EXPECT_EQ(r.sequence, (std::vector<std::uint64_t>{10, 11, 12}));
  EXPECT_EQ(batch.copied, std::vector<std::size_t>{2});  // only the newest is copied
  EXPECT_EQ(frame.at<cv::Vec3b>(0, 0)[0], 3);
  EXPECT_EQ(core.counts().stale, 2U);
  EXPECT_EQ(core.counts().received, 3U);
  EXPECT_EQ(s.calls, 0);  // taking never runs the backend

  // A single waiting image is never stale; the totals add up.
  FakeBatch one({image(13, 4)});
  const TakeResult r2 = core.take_newest(one, frame);
  ASSERT_TRUE(r2.frame.has_value());
  EXPECT_EQ(r2.frame->seq, 13U);
  EXPECT_EQ(r2.stale, 0U);
  EXPECT_EQ(core.counts().stale, 2U);
  EXPECT_EQ(core.counts().received, 4U);

  FakeBatch none({});
  const TakeResult r3 = core.take_newest(none, frame);
  EXPECT_FALSE(r3.frame.has_value());
  EXPECT_EQ(none.copies, 0);
}

TEST(DetectorCore, OverwrittenImagesAreCountedAndNeverRunOn) {
  FakeBackend::Script s;
  DetectorCore core(std::make_unique<FakeBackend>(s), kSourceRgb, 16);
  cv::Mat frame;
  // An older image overwritten while read is not stale (its header cannot be trusted).
  auto older = image(20);
  older.overwritten = true;
  FakeBatch a({older, image(21), image(22)});
  TakeResult r = core.take_newest(a, frame);
  ASSERT_TRUE(r.frame.has_value());
  EXPECT_EQ(r.stale, 1U);
  EXPECT_EQ(r.overwritten, 1U);
  EXPECT_EQ(r.sequence, (std::vector<std::uint64_t>{21, 22}));
  // The newest overwritten while copied: no frame at all, not an older one instead.
  auto newest = image(24);
  newest.overwritten = true;
  FakeBatch b({image(23), newest});
  r = core.take_newest(b, frame);
  EXPECT_FALSE(r.frame.has_value());
  EXPECT_FALSE(r.rejected);
  EXPECT_EQ(r.stale, 1U);
  EXPECT_EQ(r.overwritten, 1U);
  EXPECT_EQ(r.sequence, std::vector<std::uint64_t>{23});
  EXPECT_EQ(core.counts().overwritten, 2U);
  EXPECT_EQ(core.counts().stale, 2U);
}

TEST(DetectorCore, AnUnusableNewestImageIsRejected) {
  FakeBackend::Script s;
  DetectorCore core(std::make_unique<FakeBackend>(s), kSourceRgb, 16);
  auto bad = image(31);
  bad.usable = false;
  FakeBatch batch({image(30), bad});
  cv::Mat frame;
  const TakeResult r = core.take_newest(batch, frame);
  EXPECT_FALSE(r.frame.has_value());
  EXPECT_TRUE(r.rejected);
  EXPECT_EQ(r.stale, 1U);
  EXPECT_EQ(r.sequence, (std::vector<std::uint64_t>{30, 31}));
  EXPECT_EQ(core.counts().rejected, 1U);
}

TEST(DetectorCore, ListsCarryTheImageHeaderAndTheSourceBit) {
  FakeBackend::Script s;
  s.detections = {{{1, 2, 3, 4}, 0.9f, 1}, {{5, 6, 7, 8}, 0.4f, 0}};
  DetectorCore core(std::make_unique<FakeBackend>(s), kSourceEvents, 16);
  const FakeImage in = image(41, 7);
  auto r = core.detect(in.pixels, in.header);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->frame.stamp, in.header.stamp);
  EXPECT_EQ(r->frame.seq, 41U);
  EXPECT_EQ(r->frame.sensor_id, 3U);
  EXPECT_EQ(r->source, static_cast<std::uint32_t>(kSourceEvents));
  EXPECT_EQ(r->detections, s.detections);
  EXPECT_EQ(s.calls, 1);
  EXPECT_EQ(s.last.at<cv::Vec3b>(5, 7)[2], 7);  // the image itself went to the backend
  EXPECT_EQ(core.counts().processed, 1U);
  EXPECT_EQ(core.counts().detections, 2U);
}

TEST(DetectorCore, ListsAreCutAtTheSampleCapacity) {
  FakeBackend::Script s;
  s.detections.resize(kMaxDetections + 20, Detection{{0, 0, 1, 1}, 0.5f, 0});
  DetectorCore core(std::make_unique<FakeBackend>(s), kSourceRgb, 16);
  auto r = core.detect(image(1).pixels, image(1).header);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->detections.size(), kMaxDetections);
  EXPECT_EQ(core.counts().truncated, 20U);
  EXPECT_EQ(core.counts().detections, kMaxDetections);
}

TEST(DetectorCore, BackendExceptionsAreCountedErrorsNamingTheImage) {
  FakeBackend::Script s;
  s.fail = true;
  DetectorCore core(std::make_unique<FakeBackend>(s), kSourceRgb, 16);
  auto r = core.detect(image(77).pixels, image(77).header);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "detection failed on image seq 77: forward pass failed");
  EXPECT_EQ(core.counts().errors, 1U);
  EXPECT_EQ(core.counts().processed, 0U);
  EXPECT_EQ(core.inference().p50_ms, 0.0);  // a failed run has no times
}

// Nearest-rank percentiles (evfuse::quantile: index round(q (n - 1)) of the sorted values) over
// the newest `window` frames; the mean is over the whole run.
TEST(DetectorCore, StagePercentilesOverTheWindow) {
  FakeBackend::Script s;
  DetectorCore core(std::make_unique<FakeBackend>(s), kSourceRgb, 100);
  using Ms = std::chrono::duration<double, std::milli>;
  // Inference 1..100 ms in shuffled order, letterbox constant 2 ms, decode = inference / 10.
  std::vector<int> order(100);
  for (int i = 0; i < 100; ++i) order[static_cast<std::size_t>(i)] = (i * 37) % 100 + 1;
  for (const int ms : order) {
    s.times = {Ms(2.0), Ms(ms), Ms(ms / 10.0)};
    ASSERT_TRUE(core.detect(image(1).pixels, image(1).header).ok());
  }
  EXPECT_DOUBLE_EQ(core.inference().p50_ms, 51.0);  // sorted[round(49.5) = 50]
  EXPECT_DOUBLE_EQ(core.inference().p99_ms, 99.0);  // sorted[round(98.01) = 98]
  EXPECT_DOUBLE_EQ(core.inference().mean_ms, 50.5);
  EXPECT_DOUBLE_EQ(core.letterbox().p50_ms, 2.0);
  EXPECT_DOUBLE_EQ(core.decode().p50_ms, 5.1);
  // 100 more frames of 500 ms push the old ones out of the window; the mean keeps them.
  for (int i = 0; i < 100; ++i) {
    s.times = {Ms(2.0), Ms(500.0), Ms(1.0)};
    ASSERT_TRUE(core.detect(image(1).pixels, image(1).header).ok());
  }
  EXPECT_DOUBLE_EQ(core.inference().p50_ms, 500.0);
  EXPECT_DOUBLE_EQ(core.inference().p99_ms, 500.0);
  EXPECT_DOUBLE_EQ(core.inference().mean_ms, (50.5 * 100 + 500.0 * 100) / 200);
  // Half of the window replaced: 49 x 10 ms leave sorted[50] at 500 ms, 51 x 10 ms move it.
  for (int i = 0; i < 49; ++i) {
    s.times = {Ms(2.0), Ms(10.0), Ms(1.0)};
    ASSERT_TRUE(core.detect(image(1).pixels, image(1).header).ok());
  }
  EXPECT_DOUBLE_EQ(core.inference().p50_ms, 500.0);
  for (int i = 0; i < 2; ++i) {
    s.times = {Ms(2.0), Ms(10.0), Ms(1.0)};
    ASSERT_TRUE(core.detect(image(1).pixels, image(1).header).ok());
  }
  EXPECT_DOUBLE_EQ(core.inference().p50_ms, 10.0);
  EXPECT_DOUBLE_EQ(core.inference().p99_ms, 500.0);
}

TEST(DetectorCore, HealthDetailNamesEveryFieldAndTheModelFile) {
  FakeBackend::Script s;
  s.detections = {{{1, 2, 3, 4}, 0.9f, 1}};
  using Ms = std::chrono::duration<double, std::milli>;
  s.times = {Ms(1.25), Ms(12.5), Ms(0.5)};
  DetectorCore core(std::make_unique<FakeBackend>(s), kSourceRgb, 16);
  cv::Mat frame;
  FakeBatch batch({image(1), image(2)});
  ASSERT_TRUE(core.take_newest(batch, frame).frame.has_value());
  ASSERT_TRUE(core.detect(frame, image(2).header).ok());
  EXPECT_EQ(core.health_detail(),
            "frames=1 inference_p50_ms=12.500 inference_p99_ms=12.500 letterbox_p50_ms=1.250 "
            "decode_p50_ms=0.500 detections=1 stale=1 model=rgb.onnx");
  FakeBackend::Script c;
  DetectorCore cluster(std::make_unique<FakeBackend>(c, "cluster eps=6 min_points=12"),
                       kSourceEvents, 16);
  EXPECT_EQ(cluster.model_name(), "cluster");
}

}  // namespace
}  // namespace evfuse::detector
