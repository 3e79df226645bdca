#pragma once
/// @file
/// @brief detector configuration (deploy/config/detector_{rgb,eb,ef}.yaml): one instance per
/// input image stream.

#include <cstdint>
#include <filesystem>
#include <string>

#include "evfuse/config/common_params.hpp"
#include "evfuse/core/detection.hpp"
#include "evfuse/detect/config.hpp"

namespace evfuse::detector {

/// @brief Which image an instance detects on (`output.source`).
enum class Source { kRgb, kEvents, kBlended };

/// @brief "rgb", "eb" or "ef".
const char* to_string(Source s);
/// @brief The SourceMask bit of the detections of `s`.
SourceMask source_bit(Source s);

/// @brief `input:` the image stream (MONO8 or BGR8 images of any size).
struct InputParams {
  std::string image_topic;
};

/// @brief `processing:` statistics.
struct ProcessingParams {
  int stats_window_frames = 0;  ///< Stage-time percentiles over the newest this many frames.
};

/// @brief `output:`.
struct OutputParams {
  std::string detections_topic;
  Source source = Source::kRgb;       ///< SourceMask bit of the published lists.
  std::filesystem::path report_path;  ///< "" = off; else a JSON run report written at exit.
};

/// @brief The whole file.
struct Params {
  config::ServiceSection service;
  config::DdsSection dds;
  InputParams input;
  ProcessingParams processing;
  detect::DetectorParams detector;
  OutputParams output;

  /// @brief Reads every section; throws config::ConfigError naming file:line:key.
  static Params from_yaml(const config::Node& root);
  /// @brief Range checks of every section (keys as in the file).
  config::Issues validate() const;
  /// @brief What loading the YAML does not show: the detections endpoint profiles exist and the
  /// backend can be built (model file, ONNX, input size, output layout, class map).
  config::Issues preflight() const;
};

}  // namespace evfuse::detector
