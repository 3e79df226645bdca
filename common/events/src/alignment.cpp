#include "evfuse/events/alignment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "evfuse/events/filter.hpp"
#include "evfuse/geometry/transform.hpp"
#include "params_util.hpp"

namespace evfuse::events {
namespace {

constexpr double kMinW = 1e-12;
const cv::TermCriteria kUndistortCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100,
                                          1e-10);

bool supported_distortion_count(std::size_t n) {
  return n == 0 || n == 4 || n == 5 || n == 8 || n == 12 || n == 14;
}

}  // namespace

config::Issues EventAligner::Params::validate() const {
  config::Issues issues;
  detail::require_sensor(issues, "alignment.event_size", event_size);
  if (event_size.width > 32767 || event_size.height > 32767) {
    issues.push_back({"alignment.event_size", "expected at most 32767 x 32767 pixels"});
  }
  config::require_range(issues, "alignment.rgb_size.width", rgb_size.width, 1, 32767);
  config::require_range(issues, "alignment.rgb_size.height", rgb_size.height, 1, 32767);
  if (!(camera_matrix(0, 0) > 0) || !(camera_matrix(1, 1) > 0) ||
      std::abs(cv::determinant(camera_matrix)) < kMinW) {
    issues.push_back({"alignment.camera_matrix",
                      "expected an invertible camera matrix with positive focal lengths"});
  }
  if (!supported_distortion_count(distortion.size())) {
    issues.push_back({"alignment.distortion", "expected 0, 4, 5, 8, 12 or 14 coefficients"});
  }
  for (double d : distortion) {
    if (!std::isfinite(d)) issues.push_back({"alignment.distortion", "expected finite values"});
  }
  // A homography: finite, invertible, the whole sensor in front of the horizon.
  if (Status st = geometry::check_transform(transform, geometry::TransformModel::kHomography,
                                            cv::Size(event_size.width, event_size.height));
      !st) {
    issues.push_back({"alignment.transform", st.error().message});
  }
  return issues;
}

EventAligner::EventAligner(const Params& params) : params_(params) {
  detail::throw_if_invalid(params_.validate());
  const SensorSize s = params_.event_size;

  // Forward table: every event pixel -> RGB position.
  std::vector<cv::Point2f> pixels;
  pixels.reserve(static_cast<std::size_t>(s.width) * s.height);
  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x)
      pixels.emplace_back(static_cast<float>(x), static_cast<float>(y));
  }
  std::vector<cv::Point2f> undistorted = pixels;
  if (!params_.distortion.empty()) {
    cv::undistortPoints(pixels, undistorted, params_.camera_matrix, params_.distortion,
                        cv::noArray(), params_.camera_matrix, kUndistortCriteria);
  }
  event_lut_.resize(undistorted.size());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < undistorted.size(); ++i) {
    const cv::Vec3d q = params_.transform * cv::Vec3d(undistorted[i].x, undistorted[i].y, 1.0);
    event_lut_[i] =
        q[2] > kMinW ? cv::Point2f(static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2]))
                     : cv::Point2f(nan, nan);
  }

  warp_map_ = build_map(params_.rgb_size, params_.transform.inv());
  undistort_map_ = build_map(cv::Size(s.width, s.height), cv::Matx33d::eye());
}

cv::Mat EventAligner::build_map(cv::Size out_size, const cv::Matx33d& out_to_undistorted) const {
  const SensorSize s = params_.event_size;
  const bool distorted = !params_.distortion.empty();

  // With distortion, only undistorted positions inside the undistorted sensor outline (plus a
  // margin) are mapped back: far outside it the polynomial model can fold back onto the sensor.
  cv::Rect2d valid(-0.5, -0.5, s.width, s.height);
  if (distorted) {
    std::vector<cv::Point2f> border;
    for (int x = 0; x < s.width; ++x) {
      border.emplace_back(static_cast<float>(x), 0.0F);
      border.emplace_back(static_cast<float>(x), static_cast<float>(s.height - 1));
    }
    for (int y = 0; y < s.height; ++y) {
      border.emplace_back(0.0F, static_cast<float>(y));
      border.emplace_back(static_cast<float>(s.width - 1), static_cast<float>(y));
    }
    std::vector<cv::Point2f> ub;
    cv::undistortPoints(border, ub, params_.camera_matrix, params_.distortion, cv::noArray(),
                        params_.camera_matrix, kUndistortCriteria);
    float x0 = ub.front().x, x1 = x0, y0 = ub.front().y, y1 = y0;
    for (const cv::Point2f& p : ub) {
      x0 = std::min(x0, p.x);
      x1 = std::max(x1, p.x);
      y0 = std::min(y0, p.y);
      y1 = std::max(y1, p.y);
    }
    valid = cv::Rect2d(x0 - 2.0, y0 - 2.0, x1 - x0 + 4.0, y1 - y0 + 4.0);
  }

  const cv::Matx33d k_inv = params_.camera_matrix.inv();
  cv::Mat map(out_size, CV_16SC2, cv::Scalar(-1, -1));
  std::vector<cv::Point3d> normalized;
  std::vector<int> columns;
  std::vector<cv::Point2d> source;
  for (int v = 0; v < out_size.height; ++v) {
    auto* row = map.ptr<cv::Vec2s>(v);
    normalized.clear();
    columns.clear();
    source.clear();
    for (int u = 0; u < out_size.width; ++u) {
      const cv::Vec3d q = out_to_undistorted * cv::Vec3d(u, v, 1.0);
      if (!(q[2] > kMinW)) continue;
      const cv::Point2d pu(q[0] / q[2], q[1] / q[2]);
      if (!distorted) {
        columns.push_back(u);
        source.push_back(pu);
      } else if (valid.contains(pu)) {
        const cv::Vec3d n = k_inv * cv::Vec3d(pu.x, pu.y, 1.0);
        columns.push_back(u);
        normalized.emplace_back(n[0] / n[2], n[1] / n[2], 1.0);
      }
    }
    if (distorted && !normalized.empty()) {
      cv::projectPoints(normalized, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), params_.camera_matrix,
                        params_.distortion, source);
    }
    for (std::size_t i = 0; i < columns.size(); ++i) {
      const double sx = std::floor(source[i].x + 0.5);
      const double sy = std::floor(source[i].y + 0.5);
      if (sx >= 0 && sx < s.width && sy >= 0 && sy < s.height) {
        row[columns[i]] = cv::Vec2s(static_cast<short>(sx), static_cast<short>(sy));
      }
    }
  }
  return map;
}

void EventAligner::warp(const cv::Mat& event_frame, cv::Mat& out) const {
  warp(event_frame, out, params_.fill);
}

void EventAligner::warp(const cv::Mat& event_frame, cv::Mat& out, double fill) const {
  CV_Assert(event_frame.rows == params_.event_size.height &&
            event_frame.cols == params_.event_size.width);
  cv::remap(event_frame, out, warp_map_, cv::noArray(), cv::INTER_NEAREST, cv::BORDER_CONSTANT,
            cv::Scalar::all(fill));
}

void EventAligner::undistort(const cv::Mat& event_frame, cv::Mat& out) const {
  CV_Assert(event_frame.rows == params_.event_size.height &&
            event_frame.cols == params_.event_size.width);
  cv::remap(event_frame, out, undistort_map_, cv::noArray(), cv::INTER_NEAREST, cv::BORDER_CONSTANT,
            cv::Scalar::all(params_.fill));
}

std::optional<cv::Point2d> EventAligner::map_point(cv::Point2d event_pixel) const {
  cv::Point2d pu = event_pixel;
  if (!params_.distortion.empty()) {
    std::vector<cv::Point2d> in{event_pixel};
    std::vector<cv::Point2d> outp;
    cv::undistortPoints(in, outp, params_.camera_matrix, params_.distortion, cv::noArray(),
                        params_.camera_matrix, kUndistortCriteria);
    pu = outp.front();
  }
  const cv::Matx33d& t = params_.transform;
  if (!(t(2, 0) * pu.x + t(2, 1) * pu.y + t(2, 2) > kMinW)) return std::nullopt;
  return geometry::apply(t, pu);
}

std::optional<cv::Point2f> EventAligner::map_event(const Event& e) const {
  if (!on_sensor(e, params_.event_size)) return std::nullopt;
  const cv::Point2f p = event_lut_[static_cast<std::size_t>(e.y) * params_.event_size.width + e.x];
  if (std::isnan(p.x)) return std::nullopt;
  return p;
}

void EventAligner::map_events(std::span<const Event> in, std::vector<cv::Point2f>& out) const {
  out.resize(in.size());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const SensorSize s = params_.event_size;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Event& e = in[i];
    out[i] = on_sensor(e, s) ? event_lut_[static_cast<std::size_t>(e.y) * s.width + e.x]
                             : cv::Point2f(nan, nan);
  }
}

}  // namespace evfuse::events
