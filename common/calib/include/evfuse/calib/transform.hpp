#pragma once
/// @file
/// @brief Fitting event pixel -> RGB pixel transforms (affine or homography): least-squares
/// fits, RANSAC, and the comparison of two transforms over the event image. The model, the
/// application of a transform and its checks: evfuse/geometry/transform.hpp.
///
/// Pixel convention (both images): the centre of pixel (i, j) is the coordinate (i, j).

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/config/issues.hpp"
#include "evfuse/geometry/transform.hpp"

namespace evfuse::calib {

/// @brief A 3x3 transform acting on (x, y, 1).
using Mat3 = cv::Matx33d;

/// @brief One correspondence: an event pixel and the RGB pixel it maps to.
struct PointPair {
  cv::Point2d event;
  cv::Point2d rgb;
  int frame = -1;  ///< RGB frame index it came from (-1 = unknown).
};

/// @brief |geometry::apply(t, pair.event) - pair.rgb|.
double transfer_error(const Mat3& t, const PointPair& pair);
/// @brief Mean transfer error over `pairs` (0 when empty).
double mean_transfer_error(const Mat3& t, std::span<const PointPair> pairs);

/// @brief Least-squares fit of `model` to `pairs` (affine: linear least squares; homography:
/// normalised DLT followed by Gauss-Newton on the transfer error). nullopt when the pairs do not
/// determine the model (too few, collinear, or a singular result).
std::optional<Mat3> fit_transform(geometry::TransformModel model, std::span<const PointPair> pairs);

/// @brief Minimal number of pairs that determine `model` (3 or 4).
int minimal_pairs(geometry::TransformModel model);

/// @brief How two transforms differ over the event image: distances in RGB pixels between
/// the points mapped by each, on a grid of the event image.
struct TransformDifference {
  double mean_px = 0;
  double max_px = 0;
  double rms_px = 0;
  int points = 0;
};

/// @brief Compares `estimate` and `reference` on a grid x step of the event image (pixel
/// centres from 0 to size - 1, both ends included).
TransformDifference compare_transforms(const Mat3& estimate, const Mat3& reference,
                                       cv::Size event_size, int grid = 32);

/// @brief RANSAC of a transform on point pairs, then a least-squares refit on the inliers.
class Ransac {
 public:
  /// @brief Settings; keys are reported under "ransac.".
  struct Params {
    double threshold_px = 8.0;  ///< Inlier when the transfer error is below this (RGB px).
    int iterations = 2000;      ///< Most hypotheses drawn.
    double confidence = 0.999;  ///< Stop early once an outlier-free sample is this likely.
    int min_inliers = 12;       ///< Fewer inliers: no result.
    std::uint64_t seed = 1;     ///< Sample order (results are reproducible).

    /// @brief threshold > 0, iterations >= 1, confidence in (0, 1), min_inliers >= 3.
    config::Issues validate() const;
  };

  /// @brief The outcome.
  struct Result {
    bool ok = false;
    Mat3 transform = Mat3::eye();
    std::vector<char> inliers;  ///< Per input pair.
    int inlier_count = 0;
    int iterations = 0;  ///< Hypotheses drawn.
  };

  /// @brief Builds the estimator; `params` must validate (throws std::invalid_argument).
  explicit Ransac(const Params& params);
  /// @brief Estimates `model` from `pairs`.
  Result process(geometry::TransformModel model, std::span<const PointPair> pairs) const;

 private:
  Params params_;
};

}  // namespace evfuse::calib
