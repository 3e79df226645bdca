#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "evfuse/vision/intrinsics.hpp"

namespace evfuse::vision {

Undistorter::Undistorter(const IntrinsicsResult& intrinsics, const Params& params)
    : in_(intrinsics), params_(params) {
  if (in_.image_size.width <= 0 || in_.image_size.height <= 0) {
    throw std::invalid_argument("Undistorter: intrinsics without an image size");
  }
  if (!(in_.camera_matrix(0, 0) > 0) || !(in_.camera_matrix(1, 1) > 0)) {
    throw std::invalid_argument("Undistorter: camera matrix needs fx, fy > 0");
  }
  out_size_ = params_.output_size.area() > 0 ? params_.output_size : in_.image_size;
  const cv::Mat dist(in_.distortion, false);
  if (params_.alpha < 0) {
    new_k_ = in_.camera_matrix;
  } else {
    const cv::Mat k = cv::getOptimalNewCameraMatrix(cv::Mat(in_.camera_matrix), dist,
                                                    in_.image_size, params_.alpha, out_size_);
    new_k_ = cv::Matx33d(k.ptr<double>());
  }
  // Fixed-point maps (CV_16SC2 + interpolation table): the fastest remap format.
  cv::initUndistortRectifyMap(cv::Mat(in_.camera_matrix), dist, cv::noArray(), cv::Mat(new_k_),
                              out_size_, CV_16SC2, map1_, map2_);
}

void Undistorter::process(const cv::Mat& in, cv::Mat& out) const {
  if (in.size() != in_.image_size) {
    throw std::invalid_argument("Undistorter: frame size differs from the calibration size");
  }
  cv::remap(in, out, map1_, map2_, params_.interpolation, cv::BORDER_CONSTANT);
}

cv::Point2d Undistorter::undistort_point(cv::Point2d distorted) const {
  std::vector<cv::Point2d> src{distorted};
  std::vector<cv::Point2d> dst;
  cv::undistortPoints(src, dst, cv::Mat(in_.camera_matrix), cv::Mat(in_.distortion), cv::noArray(),
                      cv::Mat(new_k_));
  return dst.front();
}

}  // namespace evfuse::vision
