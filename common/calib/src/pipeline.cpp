#include "evfuse/calib/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "util.hpp"

namespace evfuse::calib {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double scale_of(const Mat3& t) {
  return std::sqrt(std::abs(t(0, 0) * t(1, 1) - t(0, 1) * t(1, 0)));
}

}  // namespace

std::string_view to_string(CalibStatus s) {
  switch (s) {
    case CalibStatus::kOk:
      return "ok";
    case CalibStatus::kNoFrames:
      return "no_frames";
    case CalibStatus::kNoEvents:
      return "no_events";
    case CalibStatus::kNoMotion:
      return "no_motion";
    case CalibStatus::kTooFewPairs:
      return "too_few_pairs";
    case CalibStatus::kDegenerate:
      return "degenerate";
  }
  return "?";
}

config::Issues CalibrationParams::validate() const {
  config::Issues issues;
  auto add = [&](const config::Issues& more) {
    issues.insert(issues.end(), more.begin(), more.end());
  };
  add(event_edges.validate());
  add(rgb_edges.validate());
  add(stabilise.validate());
  add(clusters.validate());
  add(pairs.validate());
  add(ransac.validate());
  add(icp.validate());
  add(photometric.validate());
  config::require_range(issues, "frames.first", first_frame, 0, 1'000'000);
  config::require_range(issues, "frames.step", frame_step, 1, 1'000'000);
  config::require_range(issues, "frames.max_pairs", max_pairs, 0, 1'000'000);
  config::require_range(issues, "checks.min_edge_points", min_edge_points, 1, 1'000'000);
  config::require_range(issues, "checks.min_point_pairs", min_point_pairs, 4, 1'000'000'000);
  config::require_range(issues, "checks.min_spread", min_spread, 0.0, 1.0);
  config::require_range(issues, "checks.max_scale_ratio", max_scale_ratio, 1.0, 1000.0);
  config::require_range(issues, "checks.max_scale_variation", max_scale_variation, 1.0, 1000.0);
  config::require_range(issues, "checks.max_outside_fraction", max_outside_fraction, 0.0, 100.0);
  config::require_range(issues, "checks.min_consistency", min_consistency, 0.0, 1.0);
  return issues;
}

CalibrationPipeline::CalibrationPipeline(const CalibrationParams& params, SensorSize event_size,
                                         std::size_t expected_frames)
    : params_((detail::throw_if_invalid(params.validate()), params)),
      event_size_(event_size),
      expected_frames_(expected_frames),
      event_edges_(params.event_edges),
      rgb_edges_(params.rgb_edges),
      shake_(params.stabilise),
      photometric_(params.photometric) {}

void CalibrationPipeline::set_events(std::span<const Event> sorted) { events_ = sorted; }

Mat3 CalibrationPipeline::prior(cv::Size rgb) const {
  if (!params_.prior_fit) return params_.prior;
  const double ew = event_size_.width, eh = event_size_.height;
  const double s = std::min(rgb.width / ew, rgb.height / eh);
  const double tx = 0.5 * (rgb.width - 1) - s * 0.5 * (ew - 1);
  const double ty = 0.5 * (rgb.height - 1) - s * 0.5 * (eh - 1);
  return {s, 0, tx, 0, s, ty, 0, 0, 1};
}

bool CalibrationPipeline::edge_frame_wanted(int index) const {
  if (index < params_.first_frame) return false;
  if ((index - params_.first_frame) % params_.frame_step != 0) return false;
  return params_.max_pairs == 0 || static_cast<int>(frames_.size()) < params_.max_pairs;
}

bool CalibrationPipeline::interval_wanted(int index) const {
  if (!params_.photometric.enabled || index < 1) return false;
  const int k = params_.photometric.max_intervals;
  const auto n = static_cast<int>(expected_frames_);
  if (n <= 0 || n - 1 <= k) return n <= 0 ? index <= k : index < n;
  for (int j = 0; j < k; ++j) {
    const int i = 1 + static_cast<int>(std::lround(j * (n - 2.0) / std::max(1, k - 1)));
    if (i == index) return true;
  }
  return false;
}

cv::Mat CalibrationPipeline::signed_events(Microseconds t0, Microseconds t1) const {
  cv::Mat img = cv::Mat::zeros(event_size_.height, event_size_.width, CV_32F);
  auto lo = std::upper_bound(events_.begin(), events_.end(), t0,
                             [](Microseconds t, const Event& e) { return t < e.t; });
  for (auto it = lo; it != events_.end() && it->t <= t1; ++it) {
    if (it->x >= event_size_.width || it->y >= event_size_.height) continue;
    img.at<float>(it->y, it->x) += it->p == Polarity::kOn ? 1.f : -1.f;
  }
  return img;
}

void CalibrationPipeline::add_frame(const cv::Mat& frame, Microseconds t) {
  const auto t0 = std::chrono::steady_clock::now();
  const int i = index_++;
  rgb_size_ = frame.size();
  vision::to_gray(frame, gray_);
  bool valid = false;
  const cv::Point2d shake = shake_.process(gray_, valid);
  if (valid) shakes_.push_back(shake);
  bool ready = false;
  EdgeImage rgb = rgb_edges_.process(frame, ready);  // edges of frame i - 1
  if (ready && edge_frame_wanted(i - 1)) {
    EdgeImage ev = event_edges_.process(events_, event_size_, t_prev_);
    StoredFrame sf;
    sf.edges.event = std::move(ev.points);
    sf.edges.rgb = std::move(rgb.points);
    sf.edges.frame = i - 1;
    sf.shake = shake_prev_;
    const int planned = params_.max_pairs > 0 ? params_.max_pairs : 1'000'000;
    const int expected =
        expected_frames_ > 0
            ? (static_cast<int>(expected_frames_) - params_.first_frame) / params_.frame_step
            : planned;
    if (static_cast<int>(frames_.size()) <= std::min(planned, std::max(expected, 1)) / 2) {
      debug_.frame = i - 1;
      debug_.rgb = prev_frame_.clone();
      debug_.event_edges = ev.mask;
      debug_.rgb_edges = rgb.mask.clone();
      debug_.shake = shake_prev_;
    }
    frames_.push_back(std::move(sf));
  }
  frame.copyTo(prev_frame_);
  if (params_.photometric.enabled) {
    photometric_.log_image(frame, log_cur_);
    if (interval_wanted(i) && !log_prev_.empty() && !events_.empty()) {
      intervals_.push_back(
          {signed_events(t_prev_, t), log_prev_.clone(), log_cur_.clone(), shake_prev_, shake});
    }
    std::swap(log_prev_, log_cur_);
  }
  shake_prev_ = shake;
  t_prev_ = t;
  seconds_edges_ += seconds_since(t0);
}

void CalibrationPipeline::pair_points(const Mat3& prior, CalibrationResult& r,
                                      cv::Point2d mean_shake) {
  const ClusterMatcher clusters(params_.clusters);
  const PairMatcher pairs(params_.pairs);
  for (auto& f : frames_) {
    const cv::Point2f d(f.shake - mean_shake);
    for (auto& p : f.edges.rgb) p -= d;
    if (static_cast<int>(f.edges.event.size()) < params_.min_edge_points ||
        static_cast<int>(f.edges.rgb.size()) < params_.min_edge_points) {
      continue;
    }
    ClusterMatch m = clusters.process(f.edges.event, f.edges.rgb, prior);
    bool used = false;
    for (const auto& cp : m.pairs) {
      auto pp = pairs.process(f.edges.event, f.edges.rgb, cp, f.edges.frame);
      if (pp.empty()) continue;
      used = true;
      ++r.cluster_pairs;
      r.candidates.insert(r.candidates.end(), pp.begin(), pp.end());
    }
    if (f.edges.frame == debug_.frame) {
      debug_.clusters = std::move(m);
      debug_.event_points = f.edges.event;
      debug_.rgb_points = f.edges.rgb;
    }
    if (used) ++r.frames_used;
    r.edge_frames.push_back(f.edges);
  }
  r.candidate_pairs = static_cast<int>(r.candidates.size());
}

bool CalibrationPipeline::check_chain(CalibrationResult& r, const std::vector<char>& inliers,
                                      cv::Size rgb) const {
  std::vector<double> xs, ys;
  for (std::size_t i = 0; i < r.candidates.size(); ++i) {
    if (inliers[i] == 0) continue;
    xs.push_back(r.candidates[i].event.x);
    ys.push_back(r.candidates[i].event.y);
  }
  std::vector<double> xs2 = xs, ys2 = ys;
  const double sx = (detail::percentile(xs, 95) - detail::percentile(xs2, 5)) / event_size_.width;
  const double sy = (detail::percentile(ys, 95) - detail::percentile(ys2, 5)) / event_size_.height;
  if (sx < params_.min_spread || sy < params_.min_spread) {
    r.status = CalibStatus::kDegenerate;
    r.message = "point pairs span only " + std::to_string(sx) + " x " + std::to_string(sy) +
                " of the event image (checks.min_spread " + std::to_string(params_.min_spread) +
                "): the transform would be extrapolated";
    return false;
  }
  if (const std::string why = implausible(r.edge_transform, rgb); !why.empty()) {
    r.status = CalibStatus::kDegenerate;
    r.message = "implausible transform: " + why;
    return false;
  }
  return true;
}

std::string CalibrationPipeline::implausible(const Mat3& t, cv::Size rgb) const {
  const double s = scale_of(t), s0 = scale_of(prior(rgb));
  if (cv::determinant(t) <= 0) return "mirrored or singular";
  if (s > s0 * params_.max_scale_ratio || s < s0 / params_.max_scale_ratio) {
    return "scale " + std::to_string(s) + ", prior scale " + std::to_string(s0);
  }
  const double w = event_size_.width - 1.0, h = event_size_.height - 1.0;
  const cv::Point2d corners[4] = {{0, 0}, {w, 0}, {0, h}, {w, h}};
  double lo = 1e300, hi = 0;
  for (const auto& c : corners) {
    const double den = t(2, 0) * c.x + t(2, 1) * c.y + t(2, 2);
    if (den <= 0) return "the event image crosses the horizon of the homography";
    const cv::Point2d m = geometry::apply(t, c);
    const double mx = params_.max_outside_fraction * rgb.width;
    const double my = params_.max_outside_fraction * rgb.height;
    if (m.x < -mx || m.y < -my || m.x > rgb.width - 1 + mx || m.y > rgb.height - 1 + my) {
      return "event corner (" + std::to_string(c.x) + ", " + std::to_string(c.y) + ") maps to (" +
             std::to_string(m.x) + ", " + std::to_string(m.y) + "), far outside the RGB image";
    }
    const double j00 = (t(0, 0) - m.x * t(2, 0)) / den, j01 = (t(0, 1) - m.x * t(2, 1)) / den;
    const double j10 = (t(1, 0) - m.y * t(2, 0)) / den, j11 = (t(1, 1) - m.y * t(2, 1)) / den;
    const double local = std::sqrt(std::abs(j00 * j11 - j01 * j10));
    lo = std::min(lo, local);
    hi = std::max(hi, local);
  }
  if (hi > lo * params_.max_scale_variation) {
    return "local scale varies " + std::to_string(hi / lo) + "x over the event image";
  }
  return "";
}

void CalibrationPipeline::refine(CalibrationResult& r, cv::Point2d mean_shake) {
  std::vector<PhotometricInterval> iv;
  for (const auto& s : intervals_) {
    PhotometricInterval p;
    p.events = s.events;
    cv::Mat prev, cur;
    photometric_.unshake(s.log_prev, s.shake_prev - mean_shake, prev);
    photometric_.unshake(s.log_cur, s.shake_cur - mean_shake, cur);
    p.rgb_change = cur - prev;
    iv.push_back(std::move(p));
  }
  r.photometric = photometric_.process(params_.model, iv, r.edge_transform,
                                       cv::Size(event_size_.width, event_size_.height));
  if (r.photometric.accepted) {
    if (const std::string why = implausible(r.photometric.transform, rgb_size_); !why.empty()) {
      r.photometric.accepted = false;
      r.photometric.reason = "implausible refined transform: " + why;
      return;
    }
    r.transform = r.photometric.transform;
    r.refined = true;
  }
}

CalibrationResult CalibrationPipeline::finish() {
  CalibrationResult r;
  r.model = params_.model;
  r.frames_seen = index_;
  r.seconds_edges = seconds_edges_;
  if (frames_.empty()) {
    r.status = CalibStatus::kNoFrames;
    r.message = "no frame pair was processed (" + std::to_string(index_) +
                " RGB frames; the motion mask needs 3 and the chain starts at frames.first " +
                std::to_string(params_.first_frame) + ")";
    return r;
  }
  std::size_t ev_points = 0, rgb_points = 0;
  for (const auto& f : frames_) {
    ev_points += f.edges.event.size();
    rgb_points += f.edges.rgb.size();
  }
  if (events_.empty() || ev_points == 0) {
    r.status = CalibStatus::kNoEvents;
    r.message = events_.empty() ? "the event recording holds no events"
                                : "no events in the windows before the RGB frames";
    return r;
  }
  if (rgb_points == 0) {
    r.status = CalibStatus::kNoMotion;
    r.message = "no moving edges in the RGB frames";
    return r;
  }
  cv::Point2d mean(0, 0);
  for (const auto& s : shakes_) mean += s;
  if (!shakes_.empty()) mean *= 1.0 / static_cast<double>(shakes_.size());
  double var = 0;
  for (const auto& s : shakes_) var += (s - mean).dot(s - mean);
  r.shake_rms_px = shakes_.empty() ? 0 : std::sqrt(var / static_cast<double>(shakes_.size()));

  const auto t0 = std::chrono::steady_clock::now();
  pair_points(prior(rgb_size_), r, mean);
  r.debug = std::move(debug_);
  if (r.candidate_pairs < params_.min_point_pairs) {
    r.status = r.frames_used == 0 && r.cluster_pairs == 0 && r.edge_frames.empty()
                   ? CalibStatus::kNoMotion
                   : CalibStatus::kTooFewPairs;
    r.message = std::to_string(r.candidate_pairs) + " point pairs from " +
                std::to_string(frames_.size()) + " frame pairs (checks.min_point_pairs " +
                std::to_string(params_.min_point_pairs) + ")";
    return r;
  }
  const Ransac ransac(params_.ransac);
  const Ransac::Result rs = ransac.process(params_.model, r.candidates);
  r.inlier_ratio = static_cast<double>(rs.inlier_count) / r.candidate_pairs;
  if (!rs.ok) {
    r.status = CalibStatus::kTooFewPairs;
    r.message = "RANSAC found " + std::to_string(rs.inlier_count) + " inliers among " +
                std::to_string(r.candidate_pairs) + " pairs (ransac.min_inliers " +
                std::to_string(params_.ransac.min_inliers) + ")";
    return r;
  }
  r.ransac_transform = rs.transform;
  const Icp::Result icp = Icp(params_.icp).process(params_.model, r.edge_frames, rs.transform);
  r.edge_transform = icp.ok ? icp.transform : rs.transform;
  r.transform = r.edge_transform;
  r.pairs_used = static_cast<int>(icp.pairs.size());
  r.edge_error_px = mean_transfer_error(r.edge_transform, icp.pairs);
  r.seconds_chain = seconds_since(t0);
  if (!check_chain(r, rs.inliers, rgb_size_)) return r;
  const auto t1 = std::chrono::steady_clock::now();
  if (params_.photometric.enabled) refine(r, mean);
  r.seconds_photometric = seconds_since(t1);
  r.reprojection_error_px = mean_transfer_error(r.transform, icp.pairs);
  const double consistency =
      r.refined ? r.photometric.correlation_final : r.photometric.correlation_start;
  if (r.photometric.ran && consistency < params_.min_consistency) {
    r.status = CalibStatus::kDegenerate;
    r.message = "the events do not match the RGB changes under the transform (correlation " +
                std::to_string(consistency) + " < checks.min_consistency " +
                std::to_string(params_.min_consistency) +
                "; photometric: " + (r.refined ? "accepted" : r.photometric.reason) + ")";
    return r;
  }
  r.status = CalibStatus::kOk;
  return r;
}

}  // namespace evfuse::calib
