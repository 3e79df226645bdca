#include "evfuse/calib/transform.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "util.hpp"

namespace evfuse::calib {

namespace {

// Similarity that moves the centroid to 0 and the mean distance to sqrt(2) (Hartley).
Mat3 normaliser(std::span<const PointPair> pairs, bool rgb) {
  cv::Point2d c(0, 0);
  for (const auto& p : pairs) c += rgb ? p.rgb : p.event;
  c *= 1.0 / static_cast<double>(pairs.size());
  double d = 0;
  for (const auto& p : pairs) d += cv::norm((rgb ? p.rgb : p.event) - c);
  d /= static_cast<double>(pairs.size());
  const double s = d > 1e-12 ? std::sqrt(2.0) / d : 1.0;
  return {s, 0, -s * c.x, 0, s, -s * c.y, 0, 0, 1};
}

std::optional<Mat3> fit_affine(std::span<const PointPair> pairs) {
  const Mat3 ne = normaliser(pairs, false);
  const Mat3 nr = normaliser(pairs, true);
  cv::Matx33d ata = cv::Matx33d::zeros();
  cv::Vec3d atu(0, 0, 0), atv(0, 0, 0);
  for (const auto& p : pairs) {
    const cv::Point2d e = geometry::apply(ne, p.event);
    const cv::Point2d r = geometry::apply(nr, p.rgb);
    const cv::Vec3d a(e.x, e.y, 1.0);
    ata += a * a.t();
    atu += a * r.x;
    atv += a * r.y;
  }
  cv::Mat w;
  cv::SVD::compute(ata, w);
  if (w.at<double>(2) < 1e-9 * std::max(w.at<double>(0), 1e-300)) return std::nullopt;
  const cv::Vec3d x = ata.solve(atu, cv::DECOMP_CHOLESKY);
  const cv::Vec3d y = ata.solve(atv, cv::DECOMP_CHOLESKY);
  const Mat3 a(x[0], x[1], x[2], y[0], y[1], y[2], 0, 0, 1);
  Mat3 t = nr.inv() * a * ne;
  t *= 1.0 / t(2, 2);
  return t;
}

std::optional<Mat3> dlt(std::span<const PointPair> pairs) {
  const Mat3 ne = normaliser(pairs, false);
  const Mat3 nr = normaliser(pairs, true);
  cv::Mat ata = cv::Mat::zeros(9, 9, CV_64F);
  for (const auto& p : pairs) {
    const cv::Point2d e = geometry::apply(ne, p.event);
    const cv::Point2d r = geometry::apply(nr, p.rgb);
    const double r1[9] = {e.x, e.y, 1, 0, 0, 0, -r.x * e.x, -r.x * e.y, -r.x};
    const double r2[9] = {0, 0, 0, e.x, e.y, 1, -r.y * e.x, -r.y * e.y, -r.y};
    for (int i = 0; i < 9; ++i) {
      for (int j = 0; j < 9; ++j) ata.at<double>(i, j) += r1[i] * r1[j] + r2[i] * r2[j];
    }
  }
  cv::Mat w, u, vt;
  cv::SVD::compute(ata, w, u, vt);
  if (w.at<double>(7) < 1e-10 * w.at<double>(0)) return std::nullopt;
  Mat3 h;
  for (int i = 0; i < 9; ++i) h.val[i] = vt.at<double>(8, i);
  Mat3 t = nr.inv() * h * ne;
  if (std::abs(t(2, 2)) < 1e-15) return std::nullopt;
  t *= 1.0 / t(2, 2);
  return t;
}

// Gauss-Newton on sum |H(e) - r|^2 over the 8 parameters (h33 = 1), in normalised coordinates.
Mat3 refine_homography(const Mat3& start, std::span<const PointPair> pairs) {
  const Mat3 ne = normaliser(pairs, false);
  const Mat3 nr = normaliser(pairs, true);
  Mat3 h = nr * start * ne.inv();
  h *= 1.0 / h(2, 2);
  for (int it = 0; it < 10; ++it) {
    cv::Matx<double, 8, 8> jtj = cv::Matx<double, 8, 8>::zeros();
    cv::Vec<double, 8> jtr = cv::Vec<double, 8>::all(0);
    for (const auto& p : pairs) {
      const cv::Point2d e = geometry::apply(ne, p.event);
      const cv::Point2d r = geometry::apply(nr, p.rgb);
      const double w = h(2, 0) * e.x + h(2, 1) * e.y + 1.0;
      const double u = (h(0, 0) * e.x + h(0, 1) * e.y + h(0, 2)) / w;
      const double v = (h(1, 0) * e.x + h(1, 1) * e.y + h(1, 2)) / w;
      const cv::Vec<double, 8> ju(e.x / w, e.y / w, 1 / w, 0, 0, 0, -u * e.x / w, -u * e.y / w);
      const cv::Vec<double, 8> jv(0, 0, 0, e.x / w, e.y / w, 1 / w, -v * e.x / w, -v * e.y / w);
      jtj += ju * ju.t() + jv * jv.t();
      jtr += ju * (r.x - u) + jv * (r.y - v);
    }
    cv::Vec<double, 8> d;
    if (!cv::solve(jtj, jtr, d, cv::DECOMP_CHOLESKY)) break;
    for (int i = 0; i < 8; ++i) h.val[i] += d[i];
    if (cv::norm(d) < 1e-12) break;
  }
  Mat3 t = nr.inv() * h * ne;
  t *= 1.0 / t(2, 2);
  return t;
}

}  // namespace

double transfer_error(const Mat3& t, const PointPair& pair) {
  return cv::norm(geometry::apply(t, pair.event) - pair.rgb);
}

double mean_transfer_error(const Mat3& t, std::span<const PointPair> pairs) {
  if (pairs.empty()) return 0.0;
  double s = 0;
  for (const auto& p : pairs) s += transfer_error(t, p);
  return s / static_cast<double>(pairs.size());
}

int minimal_pairs(geometry::TransformModel model) {
  return model == geometry::TransformModel::kAffine ? 3 : 4;
}

std::optional<Mat3> fit_transform(geometry::TransformModel model,
                                  std::span<const PointPair> pairs) {
  if (static_cast<int>(pairs.size()) < minimal_pairs(model)) return std::nullopt;
  std::optional<Mat3> t;
  if (model == geometry::TransformModel::kAffine) {
    t = fit_affine(pairs);
  } else {
    t = dlt(pairs);
    if (t && pairs.size() > 4) t = refine_homography(*t, pairs);
  }
  if (!t || !geometry::check_invertible(*t)) return std::nullopt;
  return t;
}

TransformDifference compare_transforms(const Mat3& estimate, const Mat3& reference,
                                       cv::Size event_size, int grid) {
  TransformDifference d;
  const int nx = std::max(2, grid);
  const int ny = std::max(2, grid);
  double sum2 = 0;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const cv::Point2d p((event_size.width - 1.0) * i / (nx - 1.0),
                          (event_size.height - 1.0) * j / (ny - 1.0));
      const double e = cv::norm(geometry::apply(estimate, p) - geometry::apply(reference, p));
      d.mean_px += e;
      sum2 += e * e;
      d.max_px = std::max(d.max_px, e);
      ++d.points;
    }
  }
  d.mean_px /= d.points;
  d.rms_px = std::sqrt(sum2 / d.points);
  return d;
}

config::Issues Ransac::Params::validate() const {
  config::Issues issues;
  config::require_positive(issues, "ransac.threshold_px", threshold_px);
  config::require_range(issues, "ransac.iterations", iterations, 1, 10'000'000);
  config::require_range(issues, "ransac.confidence", confidence, 1e-6, 1 - 1e-12);
  config::require_range(issues, "ransac.min_inliers", min_inliers, 3, 1'000'000'000);
  return issues;
}

Ransac::Ransac(const Params& params) : params_(params) {
  detail::throw_if_invalid(params_.validate());
}

Ransac::Result Ransac::process(geometry::TransformModel model,
                               std::span<const PointPair> pairs) const {
  Result best;
  const int k = minimal_pairs(model);
  const auto n = static_cast<int>(pairs.size());
  if (n < std::max(k, params_.min_inliers)) return best;
  std::mt19937_64 rng(params_.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<PointPair> sample(static_cast<std::size_t>(k));
  std::vector<char> mask(pairs.size());
  double needed = params_.iterations;
  int it = 0;
  for (; it < params_.iterations && it < needed; ++it) {
    int idx[4] = {-1, -1, -1, -1};
    for (int s = 0; s < k; ++s) {
      int v = 0;
      do {
        v = pick(rng);
      } while (std::find(idx, idx + s, v) != idx + s);
      idx[s] = v;
      sample[static_cast<std::size_t>(s)] = pairs[static_cast<std::size_t>(v)];
    }
    const auto t = fit_transform(model, sample);
    if (!t) continue;
    int count = 0;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      mask[i] = transfer_error(*t, pairs[i]) < params_.threshold_px ? 1 : 0;
      count += mask[i];
    }
    if (count > best.inlier_count) {
      best.inlier_count = count;
      best.transform = *t;
      best.inliers = mask;
      const double w = static_cast<double>(count) / n;
      const double p_good = std::pow(w, k);
      if (p_good > 1 - 1e-12) {
        needed = 0;
      } else if (p_good > 0) {
        needed = std::log(1 - params_.confidence) / std::log(1 - p_good);
      }
    }
  }
  best.iterations = it;
  for (int round = 0; round < 2 && best.inlier_count >= params_.min_inliers; ++round) {
    std::vector<PointPair> in;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      if (best.inliers[i] != 0) in.push_back(pairs[i]);
    }
    const auto t = fit_transform(model, in);
    if (!t) break;
    best.transform = *t;
    best.inlier_count = 0;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      best.inliers[i] = transfer_error(*t, pairs[i]) < params_.threshold_px ? 1 : 0;
      best.inlier_count += best.inliers[i];
    }
  }
  best.ok = best.inlier_count >= params_.min_inliers;
  return best;
}

}  // namespace evfuse::calib
