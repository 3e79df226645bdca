#pragma once
/// @file
/// @brief Correspondences from edge points (paper, steps 3 and 4): DBSCAN clusters per
/// modality, cluster pairs by linear sum assignment on centroid distance, and point pairs
/// inside each cluster pair (coarse scale and shift, point assignment, outlier filter).

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/calib/dbscan.hpp"
#include "evfuse/calib/transform.hpp"
#include "evfuse/config/issues.hpp"

namespace evfuse::calib {

/// @brief Whether the points are clustered (paper) or taken as one object (previous method).
enum class MatchMode : std::uint8_t { kClusters, kSingleObject };

/// @brief One cluster of each modality, paired.
struct ClusterPair {
  std::vector<int> event;      ///< Indices into the event points.
  std::vector<int> rgb;        ///< Indices into the RGB points.
  cv::Point2d event_centroid;  ///< Median centroid, event px.
  cv::Point2d rgb_centroid;    ///< Median centroid, RGB px.
};

/// @brief What ClusterMatcher::process() found.
struct ClusterMatch {
  Clustering event;  ///< Labels of the event points.
  Clustering rgb;    ///< Labels of the RGB points.
  std::vector<ClusterPair> pairs;
};

/// @brief DBSCAN on each modality, median centroid per cluster, and the Jonker-Volgenant
/// assignment of event clusters to RGB clusters on the distance between the RGB centroid and
/// the event centroid mapped by the prior transform; pairs farther apart than
/// max_centroid_distance_px are dropped. In single-object mode all points of a modality form
/// one cluster.
class ClusterMatcher {
 public:
  /// @brief Settings; keys are reported under "clusters.".
  struct Params {
    MatchMode mode = MatchMode::kClusters;
    Dbscan::Params event{70, 2};            ///< Event DBSCAN (eps in event px).
    Dbscan::Params rgb{40, 2};              ///< RGB DBSCAN (eps in RGB px).
    int min_cluster_points = 10;            ///< Smaller clusters are ignored.
    double max_centroid_distance_px = 300;  ///< RGB px.

    /// @brief Ranges.
    config::Issues validate() const;
  };

  /// @brief Builds the matcher; `params` must validate (throws std::invalid_argument).
  explicit ClusterMatcher(const Params& params);
  /// @brief Clusters and pairs; `prior` maps event px to RGB px roughly.
  ClusterMatch process(const std::vector<cv::Point2f>& event, const std::vector<cv::Point2f>& rgb,
                       const Mat3& prior) const;

 private:
  Params params_;
};

/// @brief Point pairs inside one cluster pair: the rectangles between the lo and hi
/// percentiles of x and y of each cluster give a coarse per-axis scale and shift (T_coarse);
/// the event points mapped by T_coarse are assigned to RGB points (Jonker-Volgenant on the
/// Euclidean distance); with l_q the q-th percentile of the assignment lengths, assignment i
/// is dropped when (l_i - l_q) / l_i > outlier_ratio; the pair is kept only with at least
/// min_assignments assignments left.
class PairMatcher {
 public:
  /// @brief Settings; keys are reported under "pairs.".
  struct Params {
    double percentile_lo = 13;       ///< Rectangle, lower percentile.
    double percentile_hi = 87;       ///< Rectangle, upper percentile.
    double outlier_percentile = 70;  ///< q of l_q.
    double outlier_ratio = 0.5;      ///< Drop when (l_i - l_q) / l_i > this.
    int min_assignments = 10;        ///< M.
    int max_points = 250;            ///< Points per cluster given to the assignment (strided).

    /// @brief Ranges.
    config::Issues validate() const;
  };

  /// @brief Builds the matcher; `params` must validate (throws std::invalid_argument).
  explicit PairMatcher(const Params& params);
  /// @brief Point pairs of one cluster pair (empty when fewer than min_assignments survive).
  std::vector<PointPair> process(const std::vector<cv::Point2f>& event,
                                 const std::vector<cv::Point2f>& rgb, const ClusterPair& pair,
                                 int frame) const;
  /// @brief T_coarse of two point sets (per-axis scale and shift between their percentile
  /// rectangles).
  Mat3 coarse(const std::vector<cv::Point2d>& event, const std::vector<cv::Point2d>& rgb) const;

 private:
  Params params_;
};

}  // namespace evfuse::calib
