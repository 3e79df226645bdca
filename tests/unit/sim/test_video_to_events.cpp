// Video to events on a real video (opencv-doc's vtest.avi): frames copied with their timestamps,
// events in the transformed event view where people walk, the transform written as ground
// truth, label files that say they hold no objects.

#include <gtest/gtest.h>

#include "sim_test_util.hpp"

namespace evfuse::sim {
namespace {

const std::filesystem::path kVideo = EVFUSE_OPENCV_SAMPLES_DIR "/vtest.avi";

TEST(VideoToEvents, ConvertsARealVideo) {
  if (!std::filesystem::exists(kVideo)) GTEST_SKIP() << "missing test data: " << kVideo;
  test::TempDir dir("video");
  VideoParams p;
  p.video = kVideo;
  p.seconds = 2;
  p.transform = Mat3(1.05, 0.02, 40, -0.02, 1.05, 30, 0, 0, 1);
  p.model = geometry::TransformModel::kAffine;
  auto r = video_to_events(p, dir.path);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const auto rows = test::read_timestamps(dir.path / "rgb_timestamps.csv");
  ASSERT_EQ(static_cast<int>(rows.size()), r->frames);
  ASSERT_GE(rows.size(), 10u);
  const double step = static_cast<double>(rows[1].second - rows[0].second);
  EXPECT_EQ(rows[0].second, kFirstFrameUs.count());
  EXPECT_NEAR(static_cast<double>(rows.back().second - rows[0].second),
              step * static_cast<double>(rows.size() - 1), 1.0 * static_cast<double>(rows.size()));
  const cv::Mat first = cv::imread((dir.path / "rgb" / rows[0].first).string());
  EXPECT_EQ(first.cols, 768);
  EXPECT_EQ(first.rows, 576);
  const auto d = test::decode(dir.path / "events.raw");
  EXPECT_EQ(d.errors, 0u);
  EXPECT_EQ(d.events.size(), r->events.events);
  EXPECT_GT(r->events.events, 20000u) << "people walking give events";
  EXPECT_GE(d.events.front().t.count(), rows[0].second);
  EXPECT_LT(d.events.back().t.count(), rows.back().second);
  const auto labels = io::read_openlabel(dir.path / "labels_eb.json");
  ASSERT_TRUE(labels.ok()) << labels.error().message;
  EXPECT_NE(labels->comment.find("no ground-truth objects"), std::string::npos);
  EXPECT_EQ(labels->frames.size(), rows.size());
  for (const auto& f : labels->frames) EXPECT_TRUE(f.objects.empty());
  std::ifstream in(dir.path / "calibration_gt.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("transform: [1.05, 0.02, 40, -0.02, 1.05, 30, 0, 0, 1]"), std::string::npos);
}

TEST(VideoToEvents, MissingVideoIsAClearError) {
  test::TempDir dir("novideo");
  VideoParams p;
  p.video = "/nonexistent/clip.avi";
  auto r = video_to_events(p, dir.path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("/nonexistent/clip.avi: cannot open the video"),
            std::string::npos);
}

}  // namespace
}  // namespace evfuse::sim
