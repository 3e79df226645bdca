#include "evfuse/calib/edges.hpp"

#include <opencv2/imgproc.hpp>

#include "evfuse/events/accumulator.hpp"
#include "util.hpp"

namespace evfuse::calib {

void mask_points(const cv::Mat& mask, std::size_t budget, EdgeImage& out) {
  std::vector<cv::Point> nz;
  if (!mask.empty()) cv::findNonZero(mask, nz);
  out.total = nz.size();
  out.points.clear();
  const std::size_t n = nz.size();
  const std::size_t keep = std::min(n, std::max<std::size_t>(budget, 1));
  out.points.reserve(keep);
  for (std::size_t k = 0; k < keep; ++k) {
    const cv::Point& p = nz[k * n / keep];
    out.points.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
  }
}

void drop_small_components(cv::Mat& mask, int min_px) {
  if (min_px <= 1 || mask.empty()) return;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(n), 255);
  keep[0] = 0;
  for (int i = 1; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) < min_px) keep[static_cast<std::size_t>(i)] = 0;
  }
  for (int y = 0; y < mask.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) m[x] = keep[static_cast<std::size_t>(l[x])];
  }
}

config::Issues EventEdgeExtractor::Params::validate() const {
  config::Issues issues;
  config::require_range(issues, "event_edges.min_component_px", min_component_px, 0, 1'000'000);
  config::require_positive(issues, "event_edges.window_us", static_cast<double>(window.count()));
  config::require_range(issues, "event_edges.min_votes", min_votes, 1, 4);
  config::require_range(issues, "event_edges.max_points", max_points, 1, 10'000'000);
  return issues;
}

EventEdgeExtractor::EventEdgeExtractor(const Params& params) : params_(params) {
  detail::throw_if_invalid(params_.validate());
}

void EventEdgeExtractor::enhance(const cv::Mat& binary, cv::Mat& edges) const {
  static const cv::Mat kernels[4] = {
      (cv::Mat_<int>(3, 3) << 0, 1, 0, 0, 1, 0, 0, 1, 0),   // K_verti
      (cv::Mat_<int>(3, 3) << 0, 0, 0, 1, 1, 1, 0, 0, 0),   // K_horiz
      (cv::Mat_<int>(3, 3) << 1, 0, 0, 0, 1, 0, 0, 0, 1),   // K_diag1
      (cv::Mat_<int>(3, 3) << 0, 0, 1, 0, 1, 0, 1, 0, 0)};  // K_diag2
  cv::Mat votes = cv::Mat::zeros(binary.size(), CV_8UC1);
  cv::Mat hit;
  for (const auto& k : kernels) {
    cv::morphologyEx(binary, hit, cv::MORPH_HITMISS, k);
    votes += hit / 255;
  }
  cv::compare(votes, params_.min_votes, edges, cv::CMP_GE);
}

EdgeImage EventEdgeExtractor::process(std::span<const Event> sorted, SensorSize sensor,
                                      Microseconds t) const {
  EdgeImage out;
  const auto in = events::events_in_window(sorted, t + Microseconds{1}, params_.window);
  cv::Mat binary;
  events::render_binary(in, sensor, binary);
  if (params_.enhance) {
    enhance(binary, out.mask);
  } else {
    out.mask = binary;
  }
  drop_small_components(out.mask, params_.min_component_px);
  mask_points(out.mask, static_cast<std::size_t>(params_.max_points), out);
  return out;
}

config::Issues RgbEdgeExtractor::Params::validate() const {
  config::Issues issues = motion.validate();
  config::require_range(issues, "rgb_edges.canny_low", canny_low, 0, 10'000);
  config::require_range(issues, "rgb_edges.canny_high", canny_high, canny_low, 10'000);
  if (blur_kernel > 1 && blur_kernel % 2 == 0) {
    issues.push_back({"rgb_edges.blur_kernel", "expected 0, 1 or an odd size"});
  }
  config::require_range(issues, "rgb_edges.blur_kernel", blur_kernel, 0, 31);
  if (mask_dilate % 2 == 0) issues.push_back({"rgb_edges.mask_dilate", "expected an odd size"});
  config::require_range(issues, "rgb_edges.mask_dilate", mask_dilate, 1, 63);
  config::require_range(issues, "rgb_edges.max_points", max_points, 1, 10'000'000);
  return issues;
}

RgbEdgeExtractor::RgbEdgeExtractor(const Params& params)
    : params_(params), motion_((detail::throw_if_invalid(params.validate()), params.motion)) {}

EdgeImage RgbEdgeExtractor::process(const cv::Mat& frame, bool& ready) {
  EdgeImage out;
  const vision::MotionResult& m = motion_.process(frame);
  ready = m.ready && !prev_gray_.empty();
  std::swap(gray_, prev_gray_);
  vision::to_gray(frame, prev_gray_);
  if (!ready) return out;
  if (params_.mask_dilate > 1) {
    cv::dilate(
        m.mask, mask_,
        cv::getStructuringElement(cv::MORPH_RECT, {params_.mask_dilate, params_.mask_dilate}));
  } else {
    m.mask.copyTo(mask_);
  }
  if (params_.blur_kernel > 1) {
    cv::GaussianBlur(gray_, blurred_, {params_.blur_kernel, params_.blur_kernel}, 0);
  } else {
    blurred_ = gray_;
  }
  cv::Canny(blurred_, canny_, params_.canny_low, params_.canny_high);
  cv::bitwise_and(canny_, mask_, out.mask);
  mask_points(out.mask, static_cast<std::size_t>(params_.max_points), out);
  return out;
}

void RgbEdgeExtractor::reset() {
  motion_.reset();
  prev_gray_.release();
}

config::Issues ShakeEstimator::Params::validate() const { return camera.validate(); }

ShakeEstimator::ShakeEstimator(const Params& params)
    : params_(params), rejector_((detail::throw_if_invalid(params.validate()), params.camera)) {}

cv::Point2d ShakeEstimator::process(const cv::Mat& gray, bool& valid) {
  valid = true;
  if (!params_.enabled) return {0, 0};
  if (reference_.empty()) {
    gray.copyTo(reference_);
    return {0, 0};
  }
  const vision::GlobalMotion m = rejector_.estimate(reference_, gray);
  valid = m.valid;
  return m.valid ? m.shift : cv::Point2d(0, 0);
}

}  // namespace evfuse::calib
