#pragma once
/// @file
/// @brief YAML readers of evfuse_vision: MotionPipeline::Params from the `motion:` section of
/// deploy/config/motion.yaml, and its parts (calib/config.cpp reuses them for
/// calibration_algorithm.yaml).
///
/// Layout (every key required, unknown keys are errors; keys of disabled stages are still read
/// and type-checked so a file stays valid when a stage is switched on):
/// @code
///   motion:
///     difference: two_frame        # two_frame | three_frame
///     mask: {threshold, blur_kernel, open_kernel, close_kernel}
///     stabilise: true
///     camera_motion: {max_features, quality_level, min_distance_px, block_size, lk_window,
///                     lk_levels, c_px, rule, model, scale, min_tracks, tolerance_px}
///     knn: {enabled, history, dist2_threshold, detect_shadows, learning_rate, scale}
///     gate_by_tracks: false
///     gate_radius_px: 12
/// @endcode
/// Read it from a map whose key path is `motion`, so that the keys of
/// MotionPipeline::Params::validate() ("motion.mask.threshold", ...) name lines of the file.

#include <string_view>

#include "evfuse/config/document.hpp"
#include "evfuse/vision/motion.hpp"

namespace evfuse::vision {

/// @brief Reads a `motion:` map (see the file comment) into MotionPipeline::Params. Throws
/// config::ConfigError ("file:line: key 'motion.x': ...") for a missing key, a wrong type or an
/// unknown enum value; range checks are left to MotionPipeline::Params::validate().
MotionPipeline::Params motion_from_yaml(const config::Node& n);

/// @brief Reads a `mask:` map: threshold, blur_kernel, open_kernel, close_kernel.
DifferenceParams difference_from_yaml(const config::Node& n);
/// @brief Reads a `camera_motion:` map (rule: length | residual; model: translation |
/// similarity).
CameraMotionRejector::Params camera_motion_from_yaml(const config::Node& n);
/// @brief Reads a `knn:` map without its `enabled` key.
KnnRefinement::Params knn_from_yaml(const config::Node& n);

/// @brief The YAML spelling of a difference kind: "two_frame" or "three_frame".
std::string_view to_string(MotionPipeline::Difference d);
/// @brief The YAML spelling of a flow rule: "length" or "residual".
std::string_view to_string(FlowRule r);
/// @brief The YAML spelling of a global model: "translation" or "similarity".
std::string_view to_string(GlobalModel m);

}  // namespace evfuse::vision
