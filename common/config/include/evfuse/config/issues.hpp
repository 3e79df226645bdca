#pragma once
/// @file
/// @brief Validation results without YAML: config::Issue / config::Issues returned by every
/// Params::validate(), and the range helpers that append to them.
///
/// Algorithm headers include this one; only the YAML readers (each library's config.hpp and
/// common/config) include evfuse/config/document.hpp and so yaml-cpp.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "evfuse/core/time.hpp"

namespace evfuse::config {

/// @brief One problem found by Params::validate(): the full key path and what was expected.
struct Issue {
  std::string key;
  std::string message;
};
/// @brief The result of Params::validate(); empty when valid.
using Issues = std::vector<Issue>;

/// @brief Appends an issue when `value` is not > 0.
void require_positive(Issues& issues, const std::string& key, double value);
/// @brief Appends an issue when `value` is outside [lo, hi].
void require_range(Issues& issues, const std::string& key, double value, double lo, double hi);
/// @brief Appends an issue unless `start` is unset (epoch 0) or within [now - 60 s, now + 30 days]
/// on the common clock: a shared replay start in the past would replay at full speed, and a value
/// in milliseconds (1e12) lies in the year 33658.
void require_start_time(Issues& issues, const std::string& key, Timestamp start);
/// @brief Appends an issue unless `file` is empty (off) or names a file (not a folder) in an
/// existing folder this process may write: an output that could not be written would be lost
/// at exit, so it is refused before the service starts (--check-config).
void require_writable_file(Issues& issues, const std::string& key,
                           const std::filesystem::path& file);
/// @brief This machine's physical memory in bytes (sysconf), 0 if unknown.
std::uint64_t physical_memory_bytes();
/// @brief Appends an issue when a setting implies more than half of this machine's physical
/// memory: `implied_bytes` by the service's own formula, `formula` says how (for the message).
/// Size-like keys that pass their plausible range can still prefault gigabytes at start.
void require_memory(Issues& issues, const std::string& key, double implied_bytes,
                    const std::string& formula);
/// @brief Appends an issue when `value` is not one of `allowed`.
void require_one_of(Issues& issues, const std::string& key, const std::string& value,
                    const std::vector<std::string>& allowed);

}  // namespace evfuse::config
