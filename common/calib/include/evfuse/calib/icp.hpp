#pragma once
/// @file
/// @brief Point-to-point ICP between event edge points and RGB edge points, frame by frame,
/// refining one event -> RGB transform (affine or homography).

#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/calib/transform.hpp"
#include "evfuse/config/issues.hpp"

namespace evfuse::calib {

/// @brief The edge points of one frame pair: event pixels and RGB pixels (same instant).
struct EdgeFrame {
  std::vector<cv::Point2f> event;
  std::vector<cv::Point2f> rgb;
  int frame = -1;  ///< RGB frame index.
};

/// @brief Iterative closest point: every event point mapped by the current transform is paired
/// with its nearest RGB point of the same frame when closer than the current gate; the
/// transform is refitted by least squares on those pairs. The gate shrinks geometrically from
/// max_distance_px to min_distance_px (annealing), then iterations continue until the
/// transform moves less than tolerance_px over the event points.
class Icp {
 public:
  /// @brief Settings; keys are reported under "icp.".
  struct Params {
    int iterations = 30;          ///< Most iterations.
    double max_distance_px = 30;  ///< First gate (RGB px).
    double min_distance_px = 6;   ///< Final gate (RGB px).
    double anneal = 0.8;          ///< Gate factor per iteration, (0, 1].
    double tolerance_px = 0.01;   ///< Converged when no point moves more than this.
    int min_pairs = 20;           ///< Fewer pairs within the gate: stop (keep the last fit).

    /// @brief Ranges.
    config::Issues validate() const;
  };

  /// @brief The outcome.
  struct Result {
    bool ok = false;  ///< At least one refit succeeded.
    Mat3 transform = Mat3::eye();
    std::vector<PointPair> pairs;  ///< Final pairs (within the final gate).
    double mean_error_px = 0;      ///< Mean transfer error over `pairs`.
    int iterations = 0;
  };

  /// @brief Builds the refiner; `params` must validate (throws std::invalid_argument).
  explicit Icp(const Params& params);
  /// @brief Refines `initial` on `frames`.
  Result process(geometry::TransformModel model, const std::vector<EdgeFrame>& frames,
                 const Mat3& initial) const;

 private:
  Params params_;
};

}  // namespace evfuse::calib
