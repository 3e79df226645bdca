#pragma once
/// @file
/// @brief Internal helpers of evfuse_calib.

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "evfuse/config/issues.hpp"

namespace evfuse::calib::detail {

/// @brief Throws std::invalid_argument with the first issue ("key: message").
inline void throw_if_invalid(const config::Issues& issues) {
  if (!issues.empty()) {
    throw std::invalid_argument(issues.front().key + ": " + issues.front().message);
  }
}

/// @brief Linear-interpolated percentile q in [0, 100] of `v` (reordered); 0 when empty.
inline double percentile(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q / 100.0 * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  const double f = pos - static_cast<double>(lo);
  return v[lo] * (1.0 - f) + v[hi] * f;
}

}  // namespace evfuse::calib::detail
