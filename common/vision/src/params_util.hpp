#pragma once
// Internal helpers shared by the Params::validate() implementations and the constructors.

#include <stdexcept>
#include <string>

#include "evfuse/config/issues.hpp"

namespace evfuse::vision::detail {

/// Throws std::invalid_argument naming the first issue; constructors call it.
inline void throw_if_invalid(const config::Issues& issues) {
  if (!issues.empty()) {
    throw std::invalid_argument("key '" + issues.front().key + "': " + issues.front().message);
  }
}

/// 0 and 1 mean "off"; anything else must be odd and in [3, 31].
inline void require_kernel(config::Issues& issues, const std::string& key, int k) {
  if (k == 0 || k == 1) return;
  if (k < 3 || k > 31 || k % 2 == 0) {
    issues.push_back({key, "expected 0 (off) or an odd size in [3, 31], got " + std::to_string(k)});
  }
}

inline bool kernel_on(int k) { return k >= 3; }

}  // namespace evfuse::vision::detail
