#include <stdexcept>
#include <utility>

#include <opencv2/imgproc.hpp>

#include "evfuse/vision/motion.hpp"
#include "params_util.hpp"

namespace evfuse::vision {

namespace {

// Elliptical structuring elements are built once per size and kept (sizes 3..31, odd).
const cv::Mat& ellipse_kernel(int k) {
  static thread_local cv::Mat cache[16];
  cv::Mat& m = cache[(k - 1) / 2];
  if (m.empty()) m = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k));
  return m;
}

void check_same(const cv::Mat& a, const cv::Mat& b) {
  if (a.type() != CV_8UC1 || b.type() != CV_8UC1 || a.size() != b.size()) {
    throw std::invalid_argument("vision: expected two CV_8UC1 frames of equal size");
  }
}

}  // namespace

void to_gray(const cv::Mat& frame, cv::Mat& gray) {
  if (frame.type() == CV_8UC3) {
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
  } else if (frame.type() == CV_8UC1) {
    frame.copyTo(gray);
  } else {
    throw std::invalid_argument("vision: expected a CV_8UC1 or CV_8UC3 (BGR) frame");
  }
}

config::Issues DifferenceParams::validate(const std::string& prefix) const {
  config::Issues issues;
  config::require_range(issues, prefix + ".threshold", threshold, 0, 254);
  detail::require_kernel(issues, prefix + ".blur_kernel", blur_kernel);
  detail::require_kernel(issues, prefix + ".open_kernel", open_kernel);
  detail::require_kernel(issues, prefix + ".close_kernel", close_kernel);
  return issues;
}

void prefilter(const DifferenceParams& params, const cv::Mat& frame, cv::Mat& out,
               cv::Mat& scratch) {
  if (!detail::kernel_on(params.blur_kernel)) {
    to_gray(frame, out);
    return;
  }
  const cv::Size k(params.blur_kernel, params.blur_kernel);
  if (frame.type() == CV_8UC1) {
    cv::blur(frame, out, k, cv::Point(-1, -1), cv::BORDER_REPLICATE);
  } else {
    to_gray(frame, scratch);
    cv::blur(scratch, out, k, cv::Point(-1, -1), cv::BORDER_REPLICATE);
  }
}

void clean_mask(const DifferenceParams& params, cv::Mat& mask) {
  if (detail::kernel_on(params.open_kernel)) {
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, ellipse_kernel(params.open_kernel));
  }
  if (detail::kernel_on(params.close_kernel)) {
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, ellipse_kernel(params.close_kernel));
  }
}

void binary_difference(const cv::Mat& a, const cv::Mat& b, int threshold, cv::Mat& out) {
  check_same(a, b);
  // Two SIMD passes (absdiff, then a > T threshold) over the frame; `out` is reused.
  cv::absdiff(a, b, out);
  cv::threshold(out, out, threshold, 255, cv::THRESH_BINARY);
}

// ---- TwoFrameMotion --------------------------------------------------------------------------

TwoFrameMotion::TwoFrameMotion(const Params& params) : params_(params) {
  detail::throw_if_invalid(params_.validate("two_frame"));
}

void TwoFrameMotion::difference(const cv::Mat& previous, const cv::Mat& current,
                                cv::Mat& mask) const {
  binary_difference(current, previous, params_.threshold, mask);
  clean_mask(params_, mask);
}

bool TwoFrameMotion::process(const cv::Mat& frame, cv::Mat& mask) {
  prefilter(params_, frame, current_, scratch_);
  const bool ready = have_previous_ && previous_.size() == current_.size();
  if (ready) {
    difference(previous_, current_, mask);
  } else {
    mask.create(current_.size(), CV_8UC1);
    mask.setTo(0);
  }
  std::swap(current_, previous_);
  have_previous_ = true;
  return ready;
}

void TwoFrameMotion::reset() { have_previous_ = false; }

// ---- ThreeFrameMotion ------------------------------------------------------------------------

ThreeFrameMotion::ThreeFrameMotion(const Params& params) : params_(params) {
  detail::throw_if_invalid(params_.validate("three_frame"));
}

void ThreeFrameMotion::combine(const cv::Mat& binary_t, const cv::Mat& binary_t1,
                               cv::Mat& mask) const {
  check_same(binary_t, binary_t1);
  cv::bitwise_and(binary_t, binary_t1, mask);
  clean_mask(params_, mask);
}

void ThreeFrameMotion::difference(const cv::Mat& i_t2, const cv::Mat& i_t1, const cv::Mat& i_t,
                                  cv::Mat& mask) const {
  cv::Mat d1;
  cv::Mat d2;
  binary_difference(i_t, i_t1, params_.threshold, d1);
  binary_difference(i_t1, i_t2, params_.threshold, d2);
  combine(d1, d2, mask);
}

bool ThreeFrameMotion::process(const cv::Mat& frame, cv::Mat& mask) {
  prefilter(params_, frame, current_, scratch_);
  if (frames_ > 0 && previous_.size() != current_.size()) frames_ = 0;
  bool ready = false;
  if (frames_ >= 1) {
    std::swap(binary_, binary_prev_);
    binary_difference(current_, previous_, params_.threshold, binary_);
    if (frames_ >= 2) {
      combine(binary_, binary_prev_, mask);
      ready = true;
    }
  }
  if (!ready) {
    mask.create(current_.size(), CV_8UC1);
    mask.setTo(0);
  }
  std::swap(current_, previous_);
  if (frames_ < 2) ++frames_;
  return ready;
}

void ThreeFrameMotion::reset() { frames_ = 0; }

}  // namespace evfuse::vision
