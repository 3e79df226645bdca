#include "evfuse/core/stats.hpp"

#include <algorithm>
#include <cmath>

namespace evfuse {

double quantile(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const auto k = std::min(
      static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1))), v.size() - 1);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace evfuse
