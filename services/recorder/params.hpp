#pragma once
/// @file
/// @brief recorder service configuration (deploy/config/recorder.yaml).

#include <filesystem>
#include <string>
#include <vector>

#include "evfuse/config/common_params.hpp"
#include "evfuse/config/document.hpp"
#include "recorder/recorder_core.hpp"

namespace evfuse::recorder {

/// @brief The whole file.
struct Params {
  config::ServiceSection service;
  config::DdsSection dds;
  /// @brief `input.topics`: "TOPIC" (a default evfuse topic) or "TOPIC:TYPE"; empty = all the
  /// default topics.
  std::vector<std::string> topics;
  OutputParams output;
  std::string compression;            ///< `output.compression` as written (zstd | none)
  std::filesystem::path report_path;  ///< `output.report_path`: "" = off; JSON at exit

  /// @brief Reads every section; throws config::ConfigError naming file:line:key.
  static Params from_yaml(const config::Node& root);
  /// @brief Range checks (keys as in the file).
  config::Issues validate() const;
  /// @brief The topics' reader profiles exist in the profiles file (compiled into the service).
  config::Issues preflight() const;
};

}  // namespace evfuse::recorder
