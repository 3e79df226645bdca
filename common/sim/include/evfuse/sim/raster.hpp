#pragma once
/// @file
/// @brief Anti-aliased rasterisation of convex polygons with sub-pixel vertex positions.
///
/// A pixel's coverage is clamp(0.5 + d, 0, 1), d the signed distance (pixels, positive inside) of
/// its centre to the nearest edge (the minimum over the edges' half-planes). The 0.5 level lies
/// exactly on each edge and the ramp is symmetric about it, so an edge's position is preserved
/// to well below a pixel: what the event -> RGB ground truth needs.

#include <algorithm>
#include <array>
#include <cmath>
#include <span>

#include <opencv2/core.hpp>

namespace evfuse::sim {

/// @brief Half-plane edges of one convex polygon in image coordinates, ready to rasterise.
struct ConvexEdges {
  static constexpr int kMaxEdges = 32;
  std::array<double, kMaxEdges> nx{}, ny{}, c{};  ///< Inward unit normal and offset.
  int count = 0;                                  ///< 0 = degenerate polygon (nothing to draw).
  cv::Rect bounds;                                ///< Pixels that may have coverage > 0.

  /// @brief Sets up a convex polygon (any orientation, at most kMaxEdges vertices) clipped to
  /// an image of `size`.
  ConvexEdges(std::span<const cv::Point2d> poly, cv::Size size);
};

/// @brief Calls f(x, y, coverage) for every pixel of `size` that the convex polygon `poly`
/// covers (coverage in (0, 1]), row by row.
template <class F>
void rasterize(std::span<const cv::Point2d> poly, cv::Size size, F&& f) {
  const ConvexEdges e(poly, size);
  if (e.count == 0 || e.bounds.empty()) return;
  for (int y = e.bounds.y; y < e.bounds.y + e.bounds.height; ++y) {
    double lo = e.bounds.x;
    double hi = e.bounds.x + e.bounds.width - 1;
    for (int i = 0; i < e.count; ++i) {
      const double r = -0.5 - e.ny[i] * y - e.c[i];  // need nx * x >= r
      if (e.nx[i] > 1e-12) {
        lo = std::max(lo, r / e.nx[i]);
      } else if (e.nx[i] < -1e-12) {
        hi = std::min(hi, r / e.nx[i]);
      } else if (r > 0) {
        hi = lo - 1;
      }
    }
    const int x0 = static_cast<int>(std::ceil(lo));
    const int x1 = static_cast<int>(std::floor(hi));
    for (int x = x0; x <= x1; ++x) {
      double d = 1e9;
      for (int i = 0; i < e.count; ++i) d = std::min(d, e.nx[i] * x + e.ny[i] * y + e.c[i]);
      const double a = d + 0.5;
      if (a <= 0) continue;
      f(x, y, static_cast<float>(std::min(a, 1.0)));
    }
  }
}

/// @brief Area of a polygon (shoelace; absolute value).
double polygon_area(std::span<const cv::Point2d> poly);

}  // namespace evfuse::sim
