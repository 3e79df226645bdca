#pragma once
/// @file
/// @brief motion configuration (deploy/config/motion.yaml).

#include <cstdint>
#include <filesystem>
#include <string>

#include "evfuse/config/common_params.hpp"
#include "evfuse/vision/motion.hpp"

namespace evfuse::motion {

/// @brief `input:` the image stream and the frame size it must have.
struct InputParams {
  std::string image_topic;  ///< Image samples, MONO8 or BGR8
  int width = 0;            ///< px; images of another size are rejected (counted as errors)
  int height = 0;           ///< px
  bool skip_stale = true;   ///< several images waiting: process only the newest (bounded
                            ///< latency when behind); the others count as drops
};

/// @brief `processing:` how the pipeline runs.
struct ProcessingParams {
  int opencv_threads = 1;  ///< cv::setNumThreads(); 0 = OpenCV's default (all cores)
};

/// @brief `output:`.
struct OutputParams {
  std::string mask_topic;             ///< final mask, MONO8 255 = moving
  std::string difference_topic;       ///< "" = off; else the raw difference mask too
  std::uint32_t sensor_id = 0;        ///< header.sensor_id of the published masks
  std::filesystem::path report_path;  ///< "" = off; else a JSON run report written at exit
};

/// @brief The whole file.
struct Params {
  config::ServiceSection service;
  config::DdsSection dds;
  InputParams input;
  ProcessingParams processing;
  vision::MotionPipeline::Params motion;
  OutputParams output;

  /// @brief Reads every section; throws config::ConfigError naming file:line:key.
  static Params from_yaml(const config::Node& root);
  /// @brief Range checks of every section (keys as in the file).
  config::Issues validate() const;
};

}  // namespace evfuse::motion
