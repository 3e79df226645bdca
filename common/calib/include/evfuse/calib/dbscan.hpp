#pragma once
/// @file
/// @brief DBSCAN clustering of 2-D points (Ester et al. 1996) with k-d tree neighbour queries.

#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/config/issues.hpp"

namespace evfuse::calib {

/// @brief Label of a point that belongs to no cluster.
inline constexpr int kNoise = -1;

/// @brief Clusters of one point set.
struct Clustering {
  std::vector<int> labels;  ///< Per point: cluster id 0..count-1 or kNoise.
  int count = 0;            ///< Number of clusters.
};

/// @brief DBSCAN: a point is a core point when at least `min_samples` points (itself included)
/// lie within `eps` (Euclidean, inclusive); clusters are the connected components of core
/// points plus the border points within eps of a core point (a border point reachable from
/// several clusters joins the first one found, scanning points in input order); the rest is
/// noise. Cluster ids are given in the order of their first core point.
class Dbscan {
 public:
  /// @brief Settings; keys are reported under `prefix`.
  struct Params {
    double eps = 150;     ///< Neighbourhood radius, pixels.
    int min_samples = 2;  ///< s_min: neighbours (itself included) of a core point.

    /// @brief eps > 0, min_samples >= 1.
    config::Issues validate(const std::string& prefix) const;
  };

  /// @brief Builds the clusterer; `params` must validate (throws std::invalid_argument).
  explicit Dbscan(const Params& params);
  /// @brief Clusters `points`.
  Clustering process(const std::vector<cv::Point2f>& points) const;

 private:
  Params params_;
};

/// @brief Brute-force DBSCAN with the same definition (O(n^2)); the reference of the tests.
Clustering dbscan_reference(const std::vector<cv::Point2f>& points, const Dbscan::Params& params);

}  // namespace evfuse::calib
