#include "evfuse/calib/dbscan.hpp"

#include <cstdint>
#include <functional>
#include <utility>

#include "kdtree.hpp"
#include "util.hpp"

namespace evfuse::calib {

namespace {

using Neighbours = std::function<void(std::size_t, std::vector<std::uint32_t>&)>;

// Shared expansion of DBSCAN given a neighbour query.
Clustering expand(std::size_t n, int min_samples, const Neighbours& query) {
  Clustering out;
  out.labels.assign(n, kNoise);
  std::vector<char> visited(n, 0);
  std::vector<std::uint32_t> nb, nb2, frontier;
  for (std::size_t i = 0; i < n; ++i) {
    if (visited[i] != 0) continue;
    visited[i] = 1;
    query(i, nb);
    if (static_cast<int>(nb.size()) < min_samples) continue;
    const int id = out.count++;
    out.labels[i] = id;
    frontier.assign(nb.begin(), nb.end());
    for (std::size_t k = 0; k < frontier.size(); ++k) {
      const std::uint32_t j = frontier[k];
      if (out.labels[j] == kNoise) out.labels[j] = id;
      if (visited[j] != 0) continue;
      visited[j] = 1;
      query(j, nb2);
      if (static_cast<int>(nb2.size()) >= min_samples) {
        frontier.insert(frontier.end(), nb2.begin(), nb2.end());
      }
    }
  }
  return out;
}

}  // namespace

config::Issues Dbscan::Params::validate(const std::string& prefix) const {
  config::Issues issues;
  config::require_positive(issues, prefix + "eps_px", eps);
  config::require_range(issues, prefix + "min_samples", min_samples, 1, 1'000'000);
  return issues;
}

Dbscan::Dbscan(const Params& params) : params_(params) {
  detail::throw_if_invalid(params_.validate("dbscan."));
}

Clustering Dbscan::process(const std::vector<cv::Point2f>& points) const {
  if (points.empty()) return {};
  const detail::KdTree2f tree(points);
  // nanoflann compares squared distances with <, so widen by a hair to include eps itself.
  const float radius = static_cast<float>(params_.eps) * (1.0f + 1e-6f);
  std::vector<std::pair<std::uint32_t, float>> found;
  return expand(points.size(), params_.min_samples,
                [&](std::size_t i, std::vector<std::uint32_t>& nb) {
                  tree.radius(points[i], radius, found);
                  nb.clear();
                  for (const auto& [j, d2] : found) nb.push_back(j);
                });
}

Clustering dbscan_reference(const std::vector<cv::Point2f>& points, const Dbscan::Params& params) {
  const double eps2 = params.eps * params.eps;
  return expand(points.size(), params.min_samples,
                [&](std::size_t i, std::vector<std::uint32_t>& nb) {
                  nb.clear();
                  for (std::size_t j = 0; j < points.size(); ++j) {
                    const double dx = points[i].x - points[j].x;
                    const double dy = points[i].y - points[j].y;
                    if (dx * dx + dy * dy <= eps2) nb.push_back(static_cast<std::uint32_t>(j));
                  }
                });
}

}  // namespace evfuse::calib
