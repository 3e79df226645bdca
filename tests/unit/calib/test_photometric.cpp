#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "evfuse/calib/photometric.hpp"

namespace evfuse::calib {
namespace {

// Log image of textured discs at positions `c` (RGB px) over a constant background.
cv::Mat scene(cv::Size size, const std::vector<cv::Point2d>& c) {
  cv::Mat img(size, CV_32F, cv::Scalar(std::log(0.3)));
  for (std::size_t k = 0; k < c.size(); ++k) {
    cv::circle(img, c[k], 18 + static_cast<int>(k % 3) * 6,
               cv::Scalar(std::log(0.05 + 0.1 * static_cast<double>(k % 4))), cv::FILLED,
               cv::LINE_AA);
  }
  cv::GaussianBlur(img, img, cv::Size(), 1.0);
  return img;
}

TEST(Photometric, RefinesAnOffsetTransformToTheTruth) {
  const cv::Size rgb(800, 600), ev(320, 240);
  const Mat3 truth(2.4, -0.03, 20, 0.03, 2.4, 15, 1e-5, -1e-5, 1);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(100, 700), uy(80, 520);
  std::vector<PhotometricInterval> iv;
  for (int k = 0; k < 6; ++k) {
    std::vector<cv::Point2d> a, b;
    for (int o = 0; o < 6; ++o) {
      a.emplace_back(ux(rng), uy(rng));
      b.push_back(a.back() + cv::Point2d(6, 3));
    }
    PhotometricInterval p;
    p.rgb_change = scene(rgb, b) - scene(rgb, a);
    // Events: the change seen through the true transform, quantised by a 0.2 threshold.
    cv::Mat mx(ev, CV_32F), my(ev, CV_32F);
    for (int y = 0; y < ev.height; ++y) {
      for (int x = 0; x < ev.width; ++x) {
        const cv::Point2d q =
            geometry::apply(truth, {static_cast<double>(x), static_cast<double>(y)});
        mx.at<float>(y, x) = static_cast<float>(q.x);
        my.at<float>(y, x) = static_cast<float>(q.y);
      }
    }
    cv::Mat seen;
    cv::remap(p.rgb_change, seen, mx, my, cv::INTER_LINEAR);
    p.events = seen / 0.2;
    for (auto it = p.events.begin<float>(); it != p.events.end<float>(); ++it) {
      *it = std::trunc(*it);
    }
    iv.push_back(std::move(p));
  }
  PhotometricRefiner::Params params;
  params.rgb_scale = 1.0;
  params.hot_pixel_fraction = 1.0;
  const PhotometricRefiner refiner(params);
  const Mat3 start = Mat3(1.01, 0, 6, 0, 0.99, -5, 0, 0, 1) * truth;
  ASSERT_GT(compare_transforms(start, truth, ev).mean_px, 5.0);
  const auto r = refiner.process(geometry::TransformModel::kHomography, iv, start, ev);
  ASSERT_TRUE(r.ran);
  EXPECT_TRUE(r.accepted) << r.reason;
  EXPECT_GT(r.correlation_final, r.correlation_start);
  EXPECT_LT(compare_transforms(r.transform, truth, ev).mean_px, 0.3);
  // Too few intervals: skipped, the start is kept.
  const auto skipped = refiner.process(geometry::TransformModel::kHomography, {iv[0]}, start, ev);
  EXPECT_FALSE(skipped.ran);
  EXPECT_EQ(cv::norm(cv::Mat(skipped.transform), cv::Mat(start)), 0.0);
}

}  // namespace
}  // namespace evfuse::calib
