#pragma once
/// @file
/// @brief Small statistics helpers shared by benchmarks and health reporting.

#include <vector>

namespace evfuse {

/// @brief Nearest-rank quantile q in [0, 1] of `v` (0 when empty); reorders `v`.
double quantile(std::vector<double>& v, double q);

}  // namespace evfuse
