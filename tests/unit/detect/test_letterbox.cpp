#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "evfuse/detect/letterbox.hpp"

namespace evfuse::detect {
namespace {

constexpr float kPad = 114.0f / 255.0f;

void expect_box(const Box& got, const Box& want) {
  EXPECT_NEAR(got.x, want.x, 1e-4);
  EXPECT_NEAR(got.y, want.y, 1e-4);
  EXPECT_NEAR(got.width, want.width, 1e-4);
  EXPECT_NEAR(got.height, want.height, 1e-4);
}

float at(const cv::Mat& blob, int c, int y, int x) {
  return blob.ptr<float>()[(c * blob.size[2] + y) * blob.size[3] + x];
}

TEST(Letterbox, GeometryOfANonSquareImage) {
  // 100 x 60 into 64 x 64: r = min(64/60, 64/100) = 0.64, 60 * 0.64 = 38.4 -> 38 rows,
  // dh = (64 - 38) / 2 = 13: 13 rows of padding above and below.
  const auto g = letterbox_geometry({100, 60}, {64, 64});
  EXPECT_DOUBLE_EQ(g.scale, 0.64);
  EXPECT_EQ(g.resized, cv::Size(64, 38));
  EXPECT_EQ(g.left, 0);
  EXPECT_EQ(g.top, 13);
  // A box inside the image: ((x - left) / r, (y - top) / r), size / r.
  expect_box(g.to_source({10, 20, 32, 16}), {15.625f, 10.9375f, 50, 25});
  expect_box(g.to_net({15.625f, 10.9375f, 50, 25}), {10, 20, 32, 16});
  // Clipped to the source: y from -17.19 to 39.06 px, x 53.9 .. 83.6.
  expect_box(g.to_source({34.5f, 2, 19, 36}), {53.90625f, 0, 29.6875f, 39.0625f});
  // Right and bottom edges: x2 = 70 / 0.64 = 109.4 -> 100, y2 = 57 / 0.64 = 89.1 -> 60.
  expect_box(g.to_source({50, 40, 20, 30}), {78.125f, 42.1875f, 21.875f, 17.8125f});
  // Entirely inside the top padding: zero height.
  EXPECT_EQ(g.to_source({6, -8, 12, 16}).height, 0.0f);
}

TEST(Letterbox, RoundsLikePython) {
  // 100 x 61: 61 * 0.64 = 39.04 -> 39 rows, dh = 12.5: top round(12.4) = 12, bottom 13.
  auto g = letterbox_geometry({100, 61}, {64, 64});
  EXPECT_EQ(g.resized, cv::Size(64, 39));
  EXPECT_EQ(g.top, 12);
  // 8 x 5 into 4 x 4: r = 0.5, 5 * 0.5 = 2.5 -> 2 (Python rounds half to even), dh = 1.
  g = letterbox_geometry({8, 5}, {4, 4});
  EXPECT_EQ(g.resized, cv::Size(4, 2));
  EXPECT_EQ(g.top, 1);
  // Scale-up (scaleup=True): 20 x 10 into 64 x 64, r = 3.2.
  g = letterbox_geometry({20, 10}, {64, 64});
  EXPECT_DOUBLE_EQ(g.scale, 3.2);
  EXPECT_EQ(g.resized, cv::Size(64, 32));
  EXPECT_EQ(g.top, 16);
  // Portrait: padding on the left.
  g = letterbox_geometry({30, 60}, {64, 64});
  EXPECT_EQ(g.resized, cv::Size(32, 64));
  EXPECT_EQ(g.left, 16);
  EXPECT_EQ(g.top, 0);
}

TEST(Letterbox, PixelExactWithoutResize) {
  // 4 x 2 into 4 x 4: r = 1, no resize, one row of 114 above and below; planes R, G, B.
  cv::Mat img(2, 4, CV_8UC3);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 4; ++x) {
      img.at<cv::Vec3b>(y, x) = {static_cast<uchar>(10 * x + y), static_cast<uchar>(100 + x),
                                 static_cast<uchar>(200 + y)};
    }
  }
  cv::Mat blob, scratch;
  const auto g = letterbox(img, {4, 4}, blob, scratch);
  EXPECT_EQ(g.top, 1);
  ASSERT_EQ(blob.dims, 4);
  EXPECT_EQ(blob.type(), CV_32F);
  EXPECT_EQ(std::vector<int>(blob.size.p, blob.size.p + 4), (std::vector<int>{1, 3, 4, 4}));
  for (int x = 0; x < 4; ++x) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(at(blob, c, 0, x), kPad);
      EXPECT_EQ(at(blob, c, 3, x), kPad);
    }
    for (int y = 0; y < 2; ++y) {
      EXPECT_EQ(at(blob, 0, y + 1, x), static_cast<float>(200 + y) / 255.0f);  // R = BGR[2]
      EXPECT_EQ(at(blob, 1, y + 1, x), static_cast<float>(100 + x) / 255.0f);
      EXPECT_EQ(at(blob, 2, y + 1, x), static_cast<float>(10 * x + y) / 255.0f);
    }
  }
}

TEST(Letterbox, PixelExactAgainstYolov7WithPythonCv2) {
  // 3 x 2 BGR into 6 x 6 (r = 2, resized 6 x 4, top 1): reference from YOLOv7's letterbox() with
  // python3-opencv 4.6 (cv2.resize INTER_LINEAR, copyMakeBorder 114), planes in RGB order.
  const uchar bgr[2][3][3] = {{{10, 20, 30}, {40, 50, 60}, {70, 80, 90}},
                              {{200, 150, 100}, {0, 255, 128}, {33, 66, 99}}};
  cv::Mat img(2, 3, CV_8UC3);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 3; ++x)
      img.at<cv::Vec3b>(y, x) = {bgr[y][x][0], bgr[y][x][1], bgr[y][x][2]};
  }
  const int ref[3][6][6] = {{{114, 114, 114, 114, 114, 114},
                             {30, 37, 52, 67, 82, 90},
                             {48, 55, 70, 81, 88, 92},
                             {83, 90, 104, 107, 100, 97},
                             {100, 107, 121, 121, 106, 99},
                             {114, 114, 114, 114, 114, 114}},
                            {{114, 114, 114, 114, 114, 114},
                             {20, 27, 42, 57, 72, 80},
                             {53, 65, 89, 95, 83, 77},
                             {118, 139, 182, 170, 103, 70},
                             {150, 176, 229, 208, 113, 66},
                             {114, 114, 114, 114, 114, 114}},
                            {{114, 114, 114, 114, 114, 114},
                             {10, 17, 32, 47, 62, 70},
                             {58, 51, 37, 38, 53, 61},
                             {153, 117, 46, 18, 34, 42},
                             {200, 150, 50, 8, 25, 33},
                             {114, 114, 114, 114, 114, 114}}};
  cv::Mat blob, scratch;
  letterbox(img, {6, 6}, blob, scratch);
  for (int c = 0; c < 3; ++c) {
    for (int y = 0; y < 6; ++y) {
      for (int x = 0; x < 6; ++x) {
        EXPECT_EQ(at(blob, c, y, x), static_cast<float>(ref[c][y][x]) / 255.0f)
            << "c " << c << " y " << y << " x " << x;
      }
    }
  }
}

TEST(Letterbox, GreyIsReplicatedAndScratchIsReused) {
  cv::Mat grey(60, 100, CV_8UC1);
  cv::randu(grey, 0, 256);
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  cv::Mat blob_grey, blob_bgr, scratch;
  letterbox(grey, {64, 64}, blob_grey, scratch);
  // A different geometry first: the padding strips must be refilled for the next image.
  cv::Mat other(64, 30, CV_8UC3, cv::Scalar(1, 2, 3));
  cv::Mat blob_other;
  letterbox(other, {64, 64}, blob_other, scratch);
  EXPECT_EQ(at(blob_other, 0, 32, 32), 3.0f / 255.0f);
  EXPECT_EQ(at(blob_other, 0, 32, 16), kPad);
  letterbox(bgr, {64, 64}, blob_bgr, scratch);
  EXPECT_EQ(cv::norm(blob_grey, blob_bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(at(blob_bgr, 0, 0, 0), kPad);
  EXPECT_EQ(at(blob_bgr, 2, 63, 63), kPad);
  cv::Mat fresh_blob, fresh_scratch;
  letterbox(bgr, {64, 64}, fresh_blob, fresh_scratch);
  EXPECT_EQ(cv::norm(fresh_blob, blob_bgr, cv::NORM_INF), 0.0);
}

TEST(Letterbox, RejectsOtherImageTypes) {
  cv::Mat blob, scratch;
  EXPECT_THROW(letterbox(cv::Mat(4, 4, CV_32FC3), {4, 4}, blob, scratch), std::invalid_argument);
  EXPECT_THROW(letterbox(cv::Mat(4, 4, CV_8UC4), {4, 4}, blob, scratch), std::invalid_argument);
  EXPECT_THROW(letterbox_geometry({0, 4}, {4, 4}), std::invalid_argument);
}

}  // namespace
}  // namespace evfuse::detect
