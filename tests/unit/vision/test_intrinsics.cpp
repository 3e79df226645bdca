// Chessboard intrinsics on OpenCV's left01..left14 (9x6 inner corners; left10 does not exist),
// the YAML round trip, and the Undistorter.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "evfuse/vision/intrinsics.hpp"

namespace {

namespace vis = evfuse::vision;
namespace fs = std::filesystem;

const std::string kDir = EVFUSE_OPENCV_SAMPLES_DIR;

std::vector<std::string> left_images() {
  std::vector<std::string> paths;
  for (int i = 1; i <= 14; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "/left%02d.jpg", i);
    if (fs::exists(kDir + name)) paths.push_back(kDir + name);
  }
  return paths;
}

// One calibration shared by the tests (it takes about a second).
const evfuse::Result<vis::IntrinsicsResult>& calibration() {
  static const evfuse::Result<vis::IntrinsicsResult> r =
      vis::calibrate_chessboard(left_images(), cv::Size(9, 6), 25.0);
  return r;
}

#define REQUIRE_IMAGES()                                                                \
  if (left_images().size() < 13) {                                                      \
    GTEST_SKIP() << "needs " << kDir << "/left01.jpg..left14.jpg (Debian: opencv-doc)"; \
  }

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("evfuse_vision_" + std::to_string(::getpid()) + "_" + name);
}

TEST(Intrinsics, ChessboardCalibrationOnLeftImages) {
  REQUIRE_IMAGES();
  const auto& r = calibration();
  ASSERT_TRUE(r.ok()) << r.error().message;
  std::printf(
      "[intrinsics] rms=%.4f px fx=%.2f fy=%.2f cx=%.2f cy=%.2f k1=%.4f k2=%.4f used=%zu "
      "rejected=%zu\n",
      r->rms_px, r->camera_matrix(0, 0), r->camera_matrix(1, 1), r->camera_matrix(0, 2),
      r->camera_matrix(1, 2), r->distortion[0], r->distortion[1], r->used_images.size(),
      r->rejected_images.size());
  EXPECT_LT(r->rms_px, 0.5);
  EXPECT_EQ(r->image_size, cv::Size(640, 480));
  EXPECT_EQ(r->used_images.size() + r->rejected_images.size(), left_images().size());
  EXPECT_GE(r->used_images.size(), 11U);
  ASSERT_EQ(r->per_image_rms_px.size(), r->used_images.size());
  for (double e : r->per_image_rms_px) EXPECT_LT(e, 1.5);  // worst image: 1.22 px
  ASSERT_EQ(r->distortion.size(), 5U);
  // A plausible pinhole camera for 640x480: square pixels, principal point near the centre.
  EXPECT_NEAR(r->camera_matrix(0, 0) / r->camera_matrix(1, 1), 1.0, 0.02);
  EXPECT_NEAR(r->camera_matrix(0, 2), 320, 40);
  EXPECT_NEAR(r->camera_matrix(1, 2), 240, 40);
  EXPECT_LT(r->distortion[0], 0.0);  // visible barrel distortion
}

TEST(Intrinsics, UnreadableAndBoardlessImagesAreRejected) {
  REQUIRE_IMAGES();
  std::vector<std::string> paths = left_images();
  const fs::path blank = temp_file("blank.png");
  cv::imwrite(blank.string(), cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)));
  paths.push_back(blank.string());
  paths.push_back("/nonexistent/x.png");
  std::size_t calls = 0, found = 0;
  const auto r = vis::calibrate_chessboard(
      paths, cv::Size(9, 6), 25.0,
      [&](std::size_t done, std::size_t total, const std::string&, bool board) {
        EXPECT_EQ(total, paths.size());
        EXPECT_EQ(done, ++calls);
        found += board ? 1 : 0;
      });
  fs::remove(blank);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(calls, paths.size() - 1);  // progress for every image read (not the unreadable one)
  EXPECT_EQ(found, r->used_images.size());
  ASSERT_GE(r->rejected_images.size(), 2U);
  EXPECT_EQ(r->rejected_images[r->rejected_images.size() - 2], blank.string());
  EXPECT_EQ(r->rejected_images.back(), "/nonexistent/x.png");
  EXPECT_EQ(r->rejection_reasons.back(), "cannot be read as an image");
}

TEST(Intrinsics, TooFewBoardsIsAnError) {
  const auto r = vis::calibrate_chessboard({"/nonexistent/a.png"}, cv::Size(9, 6), 25.0);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("only 0 of 1"), std::string::npos) << r.error().message;
  EXPECT_FALSE(vis::calibrate_chessboard({}, cv::Size(1, 6), 25.0).ok());
  const auto small = vis::calibrate_chessboard({"/nonexistent/a.png"}, cv::Size(3, 2), 25.0);
  ASSERT_FALSE(small.ok());  // OpenCV asserts on a side under 3
  EXPECT_NE(small.error().message.find("3 to 64 inner corners per side, got 3x2"),
            std::string::npos)
      << small.error().message;
  EXPECT_FALSE(vis::calibrate_chessboard({}, cv::Size(99999, 99999), 25.0).ok());
  EXPECT_FALSE(vis::calibrate_chessboard({}, cv::Size(9, 6), 0.0).ok());
}

TEST(Intrinsics, YamlRoundTripIsExact) {
  REQUIRE_IMAGES();
  const auto& r = calibration();
  ASSERT_TRUE(r.ok());
  const fs::path path = temp_file("intrinsics.yaml");
  const evfuse::Status st = vis::write_intrinsics_yaml(path.string(), r.value());
  ASSERT_TRUE(st.ok()) << st.error().message;
  const auto back = vis::read_intrinsics_yaml(path.string());
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_TRUE(back.value() == r.value());
  for (int i = 0; i < 9; ++i) EXPECT_EQ(back->camera_matrix.val[i], r->camera_matrix.val[i]);
  EXPECT_EQ(back->distortion, r->distortion);
  EXPECT_EQ(back->rms_px, r->rms_px);
  fs::remove(path);
}

TEST(Intrinsics, HandWrittenYamlWithoutCalibrationSection) {
  const fs::path path = temp_file("hand.yaml");
  std::ofstream(path) << "format: evfuse.intrinsics.v1\nimage_width: 1920\nimage_height: 1200\n"
                         "camera_matrix: [1000, 0, 960, 0, 1000, 600, 0, 0, 1]\n"
                         "distortion: [0.1, -0.2, 0, 0]\nrms_px: 0.3\n";
  const auto r = vis::read_intrinsics_yaml(path.string());
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->image_size, cv::Size(1920, 1200));
  EXPECT_EQ(r->camera_matrix(1, 2), 600.0);
  EXPECT_EQ(r->distortion.size(), 4U);
  EXPECT_TRUE(r->used_images.empty());
  fs::remove(path);
}

TEST(Intrinsics, BadYamlNamesTheKey) {
  const fs::path path = temp_file("bad.yaml");
  std::ofstream(path) << "format: evfuse.intrinsics.v1\nimage_width: 1920\nimage_height: 1200\n"
                         "camera_matrix: [1000, 0, 960, 0, 1000, 600, 0, 0]\n"
                         "distortion: [0, 0, 0, 0, 0]\nrms_px: 0.3\n";
  auto r = vis::read_intrinsics_yaml(path.string());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("camera_matrix"), std::string::npos) << r.error().message;
  std::ofstream(path) << "format: evfuse.intrinsics.v1\nimage_width: 1920\nimage_height: 1200\n"
                         "camera_matrix: [1000, 0, 960, 0, 1000, 600, 0, 0, 1]\n"
                         "distortion: [0, 0, 0, 0, 0]\nrms_px: 0.3\nfocal: 3\n";
  r = vis::read_intrinsics_yaml(path.string());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("focal"), std::string::npos) << r.error().message;
  EXPECT_FALSE(vis::read_intrinsics_yaml("/nonexistent/i.yaml").ok());
  fs::remove(path);
}

// Mean distance of the chessboard corners of each row to their least-squares line.
double row_straightness(const std::vector<cv::Point2f>& corners, cv::Size board) {
  double sum = 0;
  for (int row = 0; row < board.height; ++row) {
    std::vector<cv::Point2f> pts(corners.begin() + row * board.width,
                                 corners.begin() + (row + 1) * board.width);
    cv::Vec4f line;
    cv::fitLine(pts, line, cv::DIST_L2, 0, 0.01, 0.01);
    for (const auto& p : pts) {
      sum += std::abs((p.x - line[2]) * line[1] - (p.y - line[3]) * line[0]);
    }
  }
  return sum / static_cast<double>(corners.size());
}

TEST(Undistort, StraightensTheChessboardRows) {
  REQUIRE_IMAGES();
  const auto& r = calibration();
  ASSERT_TRUE(r.ok());
  vis::Undistorter u(r.value());  // alpha 0: only valid pixels
  EXPECT_EQ(u.output_size(), r->image_size);
  const std::string img = kDir + "/left12.jpg";
  const cv::Mat gray = cv::imread(img, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(gray.empty());
  cv::Mat und;
  u.process(gray, und);
  ASSERT_EQ(und.size(), gray.size());
  std::vector<cv::Point2f> before;
  std::vector<cv::Point2f> after;
  ASSERT_TRUE(cv::findChessboardCorners(gray, {9, 6}, before));
  ASSERT_TRUE(cv::findChessboardCorners(und, {9, 6}, after));
  cv::cornerSubPix(gray, before, {11, 11}, {-1, -1}, {3, 30, 0.001});
  cv::cornerSubPix(und, after, {11, 11}, {-1, -1}, {3, 30, 0.001});
  const double b = row_straightness(before, {9, 6});
  const double a = row_straightness(after, {9, 6});
  std::printf("[undistort left12] mean corner-to-row-line distance: %.3f px -> %.3f px\n", b, a);
  EXPECT_LT(a, 0.5 * b);
  EXPECT_LT(a, 0.3);
  // The point mapping agrees with the image: a corner undistorted analytically lands where the
  // corner detector finds it in the undistorted image.
  for (std::size_t i = 0; i < before.size(); i += 7) {
    const cv::Point2d p = u.undistort_point(before[i]);
    EXPECT_NEAR(p.x, after[i].x, 0.5);
    EXPECT_NEAR(p.y, after[i].y, 0.5);
  }
}

TEST(Undistort, ZeroDistortionIsIdentity) {
  vis::IntrinsicsResult in;
  in.image_size = {64, 48};
  in.camera_matrix = cv::Matx33d(50, 0, 32, 0, 50, 24, 0, 0, 1);
  in.distortion = {0, 0, 0, 0, 0};
  vis::UndistortParams p;
  p.alpha = -1;  // keep K
  vis::Undistorter u(in, p);
  cv::Mat img(48, 64, CV_8UC3);
  cv::RNG(3).fill(img, cv::RNG::UNIFORM, 0, 256);
  cv::Mat out;
  u.process(img, out);
  EXPECT_EQ(cv::norm(out, img, cv::NORM_INF), 0.0);
  EXPECT_THROW(u.process(cv::Mat(10, 10, CV_8UC1), out), std::invalid_argument);
  in.image_size = {};
  EXPECT_THROW(vis::Undistorter{in}, std::invalid_argument);
}

}  // namespace
