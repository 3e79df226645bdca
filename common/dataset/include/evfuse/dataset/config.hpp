#pragma once
/// @file
/// @brief YAML of `evfuse label` (deploy/config/label.yaml): every key required, unknown keys
/// are errors.
/// @code
///   label: {conf: 0.80, moving_fraction: 0.1, min_visible_fraction: 0.2,
///           min_calibration_overlap: 0.1, split: "day:train=0.8,val=0.2"}
///   quality: {min_box_events: 5, max_empty_share: 0.5, count_window: 2, max_count_jump: 3,
///             max_count_jump_ratio: 0.5}
///   configs: {event_frames: event_frames.yaml, motion: motion.yaml,
///             detector: detector_rgb.yaml, blend: blend.yaml}   # relative to the file
/// @endcode

#include <filesystem>
#include <string>

#include "evfuse/config/document.hpp"
#include "evfuse/dataset/pseudo_labels.hpp"
#include "evfuse/dataset/quality.hpp"
#include "evfuse/dataset/split.hpp"

namespace evfuse::dataset {

/// @brief The whole file.
struct LabelConfig {
  PseudoLabelParams labels;
  double min_calibration_overlap = 0.1;  ///< Share of the event sensor that must map into the
                                         ///< RGB image; less: the calibration is refused.
  std::string split = "day:train=0.8,val=0.2";  ///< SplitPlan::parse() text.
  QualityParams quality;
  std::filesystem::path event_frames_config;  ///< The event_frames service YAML (filters, window).
  std::filesystem::path motion_config;        ///< A YAML with `motion:` (the motion service's).
  std::filesystem::path detector_config;      ///< A detector service YAML (`detector:`).
  std::filesystem::path blend_config;         ///< A YAML with `blend:` (the blend service's).

  /// @brief Reads `label:`, `quality:` and `configs:`; throws config::ConfigError.
  static LabelConfig from_yaml(const config::Node& root);
  /// @brief The sections' ranges, the split plan and the share.
  config::Issues validate() const;
};

}  // namespace evfuse::dataset
