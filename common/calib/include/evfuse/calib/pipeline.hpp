#pragma once
/// @file
/// @brief The targetless calibration pipeline (paper, "Targetless calibration", plus a
/// photometric refinement): RGB frames are fed in order, with the time-sorted events of the
/// recording; finish() returns the event -> RGB transform with a status and diagnostics.
///
/// Per RGB frame i at t_i: the camera shake relative to the first frame (LK on the static
/// background); the RGB moving edges (motion mask AND Canny); for the frames chosen for the edge
/// chain, the event edges of [t_i - window, t_i]; for the intervals chosen for the photometric
/// stage, the signed event image of (t_{i-1}, t_i] and the RGB log images of frames i-1 and i.
/// finish(): RGB points are moved to the nominal (mean) camera pose; per frame, clusters and
/// point pairs; RANSAC on all pairs, ICP on all frames, checks, photometric refinement.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/calib/edges.hpp"
#include "evfuse/calib/icp.hpp"
#include "evfuse/calib/matching.hpp"
#include "evfuse/calib/photometric.hpp"
#include "evfuse/calib/transform.hpp"
#include "evfuse/config/issues.hpp"
#include "evfuse/core/event.hpp"
#include "evfuse/core/time.hpp"

namespace evfuse::calib {

/// @brief How a calibration ended.
enum class CalibStatus : std::uint8_t {
  kOk,
  kNoFrames,     ///< Fewer RGB frames than the motion mask needs.
  kNoEvents,     ///< No events in the frames' windows.
  kNoMotion,     ///< No moving edges in one of the modalities.
  kTooFewPairs,  ///< Too few point pairs, or RANSAC found too few inliers.
  kDegenerate,   ///< Pairs too concentrated, or an implausible transform.
};

/// @brief "ok", "no_frames", "no_events", "no_motion", "too_few_pairs", "degenerate".
std::string_view to_string(CalibStatus s);

/// @brief Every setting of the calibration (deploy/config/calibration_algorithm.yaml).
struct CalibrationParams {
  geometry::TransformModel model = geometry::TransformModel::kHomography;
  EventEdgeExtractor::Params event_edges;
  RgbEdgeExtractor::Params rgb_edges;
  ShakeEstimator::Params stabilise;
  ClusterMatcher::Params clusters;
  PairMatcher::Params pairs;
  Ransac::Params ransac;
  Icp::Params icp;
  PhotometricRefiner::Params photometric;
  int first_frame = 2;                ///< First frame used by the edge chain (its moving edges come
                                      ///< from frames first - 1, first, first + 1).
  int frame_step = 1;                 ///< Every frame_step-th frame is used.
  int max_pairs = 40;                 ///< Frame pairs used by the edge chain (0 = all).
  int min_edge_points = 30;           ///< A frame with fewer event or RGB edge points is skipped.
  int min_point_pairs = 30;           ///< Fewer pooled point pairs: too_few_pairs.
  double min_spread = 0.2;            ///< RANSAC inliers must span this fraction of the event image
                                      ///< in x and y (5th to 95th percentile), else degenerate.
  double max_scale_ratio = 4;         ///< |scale| outside [prior / r, prior * r]: degenerate.
  double max_scale_variation = 1.5;   ///< Local scale max / min over the event-image corners
                                      ///< above this (runaway perspective): degenerate.
  double max_outside_fraction = 0.5;  ///< A mapped event-image corner farther outside the RGB
                                      ///< image than this fraction of its size: degenerate.
  double min_consistency = 0.8;       ///< When the photometric stage ran: the final transform's
                                      ///< event / RGB-change correlation below this: degenerate
                                      ///< (the edges were paired wrongly); 0 = off.
  bool prior_fit = true;     ///< Prior = the event image scaled to fit and centred in the RGB
                             ///< image; false: `prior`.
  Mat3 prior = Mat3::eye();  ///< Used when !prior_fit.

  /// @brief Ranges of every stage.
  config::Issues validate() const;
};

/// @brief A picture set for --debug-dir, of one frame.
struct DebugFrame {
  int frame = -1;
  cv::Mat rgb;                                        ///< The RGB frame (BGR).
  cv::Mat event_edges;                                ///< Event edge mask.
  cv::Mat rgb_edges;                                  ///< RGB moving-edge mask.
  std::vector<cv::Point2f> event_points, rgb_points;  ///< rgb_points in nominal pose.
  cv::Point2d shake;                                  ///< This frame's shake (nominal -> frame).
  ClusterMatch clusters;
};

/// @brief The outcome of a calibration.
struct CalibrationResult {
  CalibStatus status = CalibStatus::kNoFrames;
  std::string message;  ///< One line: why, for a status other than ok.
  geometry::TransformModel model = geometry::TransformModel::kHomography;
  Mat3 transform = Mat3::eye();         ///< Final (photometric when accepted, else edge chain).
  Mat3 edge_transform = Mat3::eye();    ///< RANSAC + ICP.
  Mat3 ransac_transform = Mat3::eye();  ///< RANSAC alone.
  double reprojection_error_px = 0;     ///< Final transform vs the final (ICP) point pairs.
  double edge_error_px = 0;             ///< Edge-chain transform vs the same pairs.
  int pairs_used = 0;                   ///< Final ICP point pairs.
  int frames_used = 0;                  ///< Frame pairs that gave point pairs.
  int frames_seen = 0;
  int cluster_pairs = 0;    ///< Cluster pairs over all frames.
  int candidate_pairs = 0;  ///< Point pairs before RANSAC.
  double inlier_ratio = 0;  ///< RANSAC inliers / candidate pairs.
  bool refined = false;     ///< The photometric result is the final transform.
  PhotometricRefiner::Result photometric;
  double shake_rms_px = 0;             ///< RMS of the estimated shake about its mean.
  std::vector<EdgeFrame> edge_frames;  ///< Edge points used by ICP (nominal pose).
  std::vector<PointPair> candidates;   ///< Point pairs before RANSAC.
  DebugFrame debug;
  double seconds_edges = 0;  ///< Time in add_frame (decoding excluded).
  double seconds_chain = 0;  ///< Clusters, pairs, RANSAC, ICP.
  double seconds_photometric = 0;
};

/// @brief Feeds frames and events, then calibrates (see the file comment).
class CalibrationPipeline {
 public:
  /// @brief `expected_frames` (0 = unknown) spreads the photometric intervals over the
  /// recording; with 0 the first max_intervals intervals are used. `params` must validate
  /// (throws std::invalid_argument).
  CalibrationPipeline(const CalibrationParams& params, SensorSize event_size,
                      std::size_t expected_frames);

  /// @brief The recording's events, time-sorted; must outlive finish().
  void set_events(std::span<const Event> sorted);
  /// @brief Feeds the next RGB frame (BGR8 or grey) taken at `t`.
  void add_frame(const cv::Mat& frame, Microseconds t);
  /// @brief Runs the chain on everything fed.
  CalibrationResult finish();
  /// @brief The prior for an RGB image of `rgb_size`.
  Mat3 prior(cv::Size rgb_size) const;

 private:
  struct StoredFrame {
    EdgeFrame edges;
    cv::Point2d shake;
  };
  struct StoredInterval {
    cv::Mat events;
    cv::Mat log_prev, log_cur;
    cv::Point2d shake_prev, shake_cur;
  };

  bool edge_frame_wanted(int index) const;
  bool interval_wanted(int index) const;
  cv::Mat signed_events(Microseconds t0, Microseconds t1) const;
  void pair_points(const Mat3& prior, CalibrationResult& r, cv::Point2d mean_shake);
  bool check_chain(CalibrationResult& r, const std::vector<char>& inliers, cv::Size rgb) const;
  std::string implausible(const Mat3& t, cv::Size rgb) const;
  void refine(CalibrationResult& r, cv::Point2d mean_shake);

  CalibrationParams params_;
  SensorSize event_size_;
  std::size_t expected_frames_;
  std::span<const Event> events_;
  EventEdgeExtractor event_edges_;
  RgbEdgeExtractor rgb_edges_;
  ShakeEstimator shake_;
  PhotometricRefiner photometric_;
  std::vector<StoredFrame> frames_;
  std::vector<StoredInterval> intervals_;
  std::vector<cv::Point2d> shakes_;
  cv::Mat gray_, log_prev_, log_cur_, prev_frame_;
  cv::Point2d shake_prev_;
  Microseconds t_prev_{0};
  cv::Size rgb_size_;
  int index_ = 0;
  DebugFrame debug_;
  double seconds_edges_ = 0;
};

}  // namespace evfuse::calib
