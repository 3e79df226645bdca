#include "evfuse/calib/icp.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "kdtree.hpp"
#include "util.hpp"

namespace evfuse::calib {

config::Issues Icp::Params::validate() const {
  config::Issues issues;
  config::require_range(issues, "icp.iterations", iterations, 0, 10'000);
  config::require_positive(issues, "icp.max_distance_px", max_distance_px);
  config::require_positive(issues, "icp.min_distance_px", min_distance_px);
  if (min_distance_px > max_distance_px) {
    issues.push_back({"icp.min_distance_px", "expected <= icp.max_distance_px"});
  }
  config::require_range(issues, "icp.anneal", anneal, 1e-3, 1.0);
  config::require_positive(issues, "icp.tolerance_px", tolerance_px);
  config::require_range(issues, "icp.min_pairs", min_pairs, 4, 1'000'000'000);
  return issues;
}

Icp::Icp(const Params& params) : params_(params) { detail::throw_if_invalid(params_.validate()); }

namespace {

void match(const std::vector<EdgeFrame>& frames,
           const std::vector<std::unique_ptr<detail::KdTree2f>>& trees, const Mat3& t, double gate,
           std::vector<PointPair>& pairs) {
  pairs.clear();
  const double gate2 = gate * gate;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (frames[f].rgb.empty()) continue;
    for (const auto& e : frames[f].event) {
      const cv::Point2d m = geometry::apply(t, cv::Point2d(e));
      const auto [idx, d2] = trees[f]->nearest(cv::Point2f(m));
      if (idx < 0 || d2 > gate2) continue;
      pairs.push_back({cv::Point2d(e), cv::Point2d(frames[f].rgb[static_cast<std::size_t>(idx)]),
                       frames[f].frame});
    }
  }
}

double max_motion(const Mat3& a, const Mat3& b, const std::vector<PointPair>& pairs) {
  double m = 0;
  for (const auto& p : pairs)
    m = std::max(m, cv::norm(geometry::apply(a, p.event) - geometry::apply(b, p.event)));
  return m;
}

}  // namespace

Icp::Result Icp::process(geometry::TransformModel model, const std::vector<EdgeFrame>& frames,
                         const Mat3& initial) const {
  Result r;
  r.transform = initial;
  std::vector<std::unique_ptr<detail::KdTree2f>> trees;
  trees.reserve(frames.size());
  for (const auto& f : frames) trees.push_back(std::make_unique<detail::KdTree2f>(f.rgb));
  double gate = params_.max_distance_px;
  std::vector<PointPair> pairs;
  for (int it = 0; it < params_.iterations; ++it) {
    match(frames, trees, r.transform, gate, pairs);
    if (static_cast<int>(pairs.size()) < params_.min_pairs) break;
    const auto t = fit_transform(model, pairs);
    if (!t) break;
    const double moved = max_motion(*t, r.transform, pairs);
    r.transform = *t;
    r.ok = true;
    r.iterations = it + 1;
    const bool annealed = gate <= params_.min_distance_px;
    gate = std::max(params_.min_distance_px, gate * params_.anneal);
    if (annealed && moved < params_.tolerance_px) break;
  }
  match(frames, trees, r.transform, params_.min_distance_px, r.pairs);
  r.mean_error_px = mean_transfer_error(r.transform, r.pairs);
  return r;
}

}  // namespace evfuse::calib
