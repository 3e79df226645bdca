#include "evfuse/sim/raster.hpp"

namespace evfuse::sim {

ConvexEdges::ConvexEdges(std::span<const cv::Point2d> poly, cv::Size size) {
  const int n = static_cast<int>(poly.size());
  if (n < 3 || n > kMaxEdges) return;
  cv::Point2d centroid{0, 0};
  double x_min = 1e300, x_max = -1e300, y_min = 1e300, y_max = -1e300;
  for (const auto& p : poly) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return;
    centroid += p;
    x_min = std::min(x_min, p.x);
    x_max = std::max(x_max, p.x);
    y_min = std::min(y_min, p.y);
    y_max = std::max(y_max, p.y);
  }
  centroid *= 1.0 / n;
  for (int i = 0; i < n; ++i) {
    const cv::Point2d a = poly[static_cast<std::size_t>(i)];
    const cv::Point2d b = poly[static_cast<std::size_t>((i + 1) % n)];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len < 1e-9) continue;
    double ux = -(b.y - a.y) / len;
    double uy = (b.x - a.x) / len;
    double cc = -(ux * a.x + uy * a.y);
    if (ux * centroid.x + uy * centroid.y + cc < 0) {
      ux = -ux;
      uy = -uy;
      cc = -cc;
    }
    nx[static_cast<std::size_t>(count)] = ux;
    ny[static_cast<std::size_t>(count)] = uy;
    c[static_cast<std::size_t>(count)] = cc;
    ++count;
  }
  if (count < 3 || polygon_area(poly) < 1e-9) {
    count = 0;
    return;
  }
  const double lim = 1e6;
  const int x0 = static_cast<int>(std::floor(std::clamp(x_min - 1, -lim, lim)));
  const int y0 = static_cast<int>(std::floor(std::clamp(y_min - 1, -lim, lim)));
  const int x1 = static_cast<int>(std::ceil(std::clamp(x_max + 1, -lim, lim)));
  const int y1 = static_cast<int>(std::ceil(std::clamp(y_max + 1, -lim, lim)));
  bounds = cv::Rect(cv::Point(x0, y0), cv::Point(x1 + 1, y1 + 1)) & cv::Rect({0, 0}, size);
}

double polygon_area(std::span<const cv::Point2d> poly) {
  double a = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto& p = poly[i];
    const auto& q = poly[(i + 1) % poly.size()];
    a += p.x * q.y - q.x * p.y;
  }
  return std::abs(a) / 2;
}

}  // namespace evfuse::sim
