#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "evfuse/vision/motion.hpp"
#include "params_util.hpp"

namespace evfuse::vision {

namespace {

double median_of(std::vector<double>& v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  double m = *mid;
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), mid));
  return m;
}

cv::Point2d map_point(const cv::Matx23d& a, double x, double y) {
  return {a(0, 0) * x + a(0, 1) * y + a(0, 2), a(1, 0) * x + a(1, 1) * y + a(1, 2)};
}

// Largest displacement of a frame corner under `a`, and the axis-aligned part of the current
// frame that the warped previous frame covers (1 px safety margin for bilinear interpolation).
void coverage(const cv::Matx23d& a, cv::Size size, double& max_shift, cv::Rect& region) {
  const double w = size.width - 1.0;
  const double h = size.height - 1.0;
  const cv::Point2d tl = map_point(a, 0, 0);
  const cv::Point2d tr = map_point(a, w, 0);
  const cv::Point2d bl = map_point(a, 0, h);
  const cv::Point2d br = map_point(a, w, h);
  max_shift = std::max({cv::norm(tl), cv::norm(tr - cv::Point2d(w, 0)),
                        cv::norm(bl - cv::Point2d(0, h)), cv::norm(br - cv::Point2d(w, h))});
  const int left = std::max(0, static_cast<int>(std::ceil(std::max(tl.x, bl.x))) + 1);
  const int top = std::max(0, static_cast<int>(std::ceil(std::max(tl.y, tr.y))) + 1);
  const int right = std::min(size.width, static_cast<int>(std::floor(std::min(tr.x, br.x))));
  const int bottom = std::min(size.height, static_cast<int>(std::floor(std::min(bl.y, br.y))));
  region = cv::Rect(left, top, std::max(0, right - left), std::max(0, bottom - top));
}

}  // namespace

config::Issues CameraMotionRejector::Params::validate() const {
  config::Issues issues;
  config::require_range(issues, "camera_motion.max_features", max_features, 1, 100'000);
  config::require_range(issues, "camera_motion.quality_level", quality_level, 1e-6, 1.0);
  config::require_range(issues, "camera_motion.min_distance_px", min_distance_px, 0.0, 1000.0);
  config::require_range(issues, "camera_motion.block_size", block_size, 2, 31);
  config::require_range(issues, "camera_motion.lk_window", lk_window, 5, 101);
  config::require_range(issues, "camera_motion.lk_levels", lk_levels, 0, 8);
  config::require_range(issues, "camera_motion.c_px", c_px, 0.0, 100.0);
  config::require_positive(issues, "camera_motion.scale", scale);
  config::require_range(issues, "camera_motion.scale", scale, 0.0, 1.0);
  config::require_range(issues, "camera_motion.min_tracks", min_tracks, 2, 100'000);
  config::require_range(issues, "camera_motion.tolerance_px", tolerance_px, 0.0, 100.0);
  return issues;
}

CameraMotionRejector::CameraMotionRejector(const Params& params) : params_(params) {
  detail::throw_if_invalid(params_.validate());
}

void CameraMotionRejector::reset() { have_previous_ = false; }

void CameraMotionRejector::build_pyramid(const cv::Mat& gray, cv::Mat& work,
                                         std::vector<cv::Mat>& pyramid) const {
  const cv::Mat* base = &gray;
  if (params_.scale < 1.0) {
    cv::resize(gray, work, cv::Size(), params_.scale, params_.scale, cv::INTER_AREA);
    base = &work;
  }
  cv::buildOpticalFlowPyramid(*base, pyramid, cv::Size(params_.lk_window, params_.lk_window),
                              params_.lk_levels, true, cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT,
                              false);
}

GlobalMotion CameraMotionRejector::track(const cv::Mat& prev_work,
                                         const std::vector<cv::Mat>& prev_pyramid,
                                         const std::vector<cv::Mat>& cur_pyramid,
                                         cv::Size full_size) {
  GlobalMotion m;
  m.valid_region = cv::Rect(cv::Point(0, 0), full_size);
  const double s = params_.scale;
  cv::goodFeaturesToTrack(prev_work, prev_points_, params_.max_features, params_.quality_level,
                          params_.min_distance_px * s, cv::noArray(), params_.block_size);
  m.features = static_cast<int>(prev_points_.size());
  if (prev_points_.empty()) return m;

  const cv::Size win(params_.lk_window, params_.lk_window);
  cv::calcOpticalFlowPyrLK(
      prev_pyramid, cur_pyramid, prev_points_, cur_points_, status_, errors_, win,
      params_.lk_levels,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01));

  // Valid tracks, in full-resolution pixels.
  std::vector<cv::Point2d> from;
  std::vector<cv::Point2d> to;
  from.reserve(prev_points_.size());
  to.reserve(prev_points_.size());
  const cv::Size work_size = prev_work.size();
  for (std::size_t i = 0; i < prev_points_.size(); ++i) {
    const cv::Point2f& q = cur_points_[i];
    if (!status_[i] || q.x < 0 || q.y < 0 || q.x > static_cast<float>(work_size.width - 1) ||
        q.y > static_cast<float>(work_size.height - 1)) {
      continue;
    }
    from.emplace_back(prev_points_[i].x / s, prev_points_[i].y / s);
    to.emplace_back(q.x / s, q.y / s);
  }
  m.tracked = static_cast<int>(from.size());
  if (from.empty()) return m;

  // Classification (paper: shorter than median + C is camera motion).
  const std::size_t n = from.size();
  std::vector<double> vx(n);
  std::vector<double> vy(n);
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] = to[i].x - from[i].x;
    vy[i] = to[i].y - from[i].y;
  }
  double mx = 0;
  double my = 0;
  if (params_.rule == FlowRule::kResidual) {
    std::vector<double> tmp = vx;
    mx = median_of(tmp);
    tmp = vy;
    my = median_of(tmp);
  }
  std::vector<double> len(n);
  for (std::size_t i = 0; i < n; ++i) len[i] = std::hypot(vx[i] - mx, vy[i] - my);
  std::vector<double> tmp = len;
  m.median_length_px = median_of(tmp);
  const double cut = m.median_length_px + params_.c_px;

  std::vector<cv::Point2d> cam_from;
  std::vector<cv::Point2d> cam_to;
  std::vector<double> cam_vx;
  std::vector<double> cam_vy;
  for (std::size_t i = 0; i < n; ++i) {
    if (len[i] < cut) {
      cam_from.push_back(from[i]);
      cam_to.push_back(to[i]);
      cam_vx.push_back(vx[i]);
      cam_vy.push_back(vy[i]);
    } else {
      m.moving_points.emplace_back(static_cast<float>(to[i].x), static_cast<float>(to[i].y));
    }
  }
  m.camera_vectors = static_cast<int>(cam_from.size());
  m.moving_vectors = static_cast<int>(m.moving_points.size());
  if (m.camera_vectors < params_.min_tracks) return m;

  // Global model on the camera-motion vectors.
  bool fitted = false;
  if (params_.model == GlobalModel::kSimilarity) {
    const cv::Mat a = cv::estimateAffinePartial2D(cam_from, cam_to, cv::noArray(), cv::RANSAC,
                                                  std::max(1.0, 2.0 * params_.c_px));
    if (!a.empty()) {
      m.transform = cv::Matx23d(a.ptr<double>());
      fitted = true;
    }
  }
  if (!fitted) {
    const double sx = median_of(cam_vx);
    const double sy = median_of(cam_vy);
    m.transform = cv::Matx23d(1, 0, sx, 0, 1, sy);
  }
  m.shift = {m.transform(0, 2), m.transform(1, 2)};
  m.valid = true;

  double max_shift = 0;
  cv::Rect region;
  coverage(m.transform, full_size, max_shift, region);
  if (max_shift > params_.tolerance_px) {
    m.compensated = true;
    m.valid_region = region;
  }
  return m;
}

GlobalMotion CameraMotionRejector::estimate(const cv::Mat& previous, const cv::Mat& current) {
  if (previous.type() != CV_8UC1 || current.type() != CV_8UC1 ||
      previous.size() != current.size()) {
    throw std::invalid_argument("CameraMotionRejector: expected two CV_8UC1 frames of equal size");
  }
  build_pyramid(previous, prev_work_, prev_pyramid_);
  build_pyramid(current, cur_work_, cur_pyramid_);
  return track(prev_pyramid_[0], prev_pyramid_, cur_pyramid_, current.size());
}

void CameraMotionRejector::compensate(const cv::Mat& previous, const GlobalMotion& motion,
                                      cv::Mat& aligned) {
  if (!motion.compensated) {
    previous.copyTo(aligned);
    return;
  }
  cv::warpAffine(previous, aligned, cv::Mat(motion.transform), previous.size(), cv::INTER_LINEAR,
                 cv::BORDER_REPLICATE);
}

bool CameraMotionRejector::process(const cv::Mat& gray, GlobalMotion& motion,
                                   cv::Mat& aligned_previous) {
  if (gray.type() != CV_8UC1) {
    throw std::invalid_argument("CameraMotionRejector: expected a CV_8UC1 frame");
  }
  if (have_previous_ && previous_.size() != gray.size()) have_previous_ = false;
  build_pyramid(gray, cur_work_, cur_pyramid_);
  bool ready = false;
  if (have_previous_) {
    motion = track(prev_pyramid_[0], prev_pyramid_, cur_pyramid_, gray.size());
    compensate(previous_, motion, aligned_previous);
    ready = true;
  } else {
    motion = GlobalMotion{};
    motion.valid_region = cv::Rect(cv::Point(0, 0), gray.size());
  }
  gray.copyTo(previous_);
  std::swap(prev_pyramid_, cur_pyramid_);
  have_previous_ = true;
  return ready;
}

}  // namespace evfuse::vision
