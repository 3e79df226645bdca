#pragma once
/// @file
/// @brief YAML of the event -> RGB transform, in the files that carry one: the result of
/// `evfuse calibrate` (`model:` and `transform:`, written with yaml-cpp) and calibration_gt.yaml of
/// `evfuse simulate` (`transform:` and `transform_model:`, shortest round-trip decimals).
/// `transform` is always 9 numbers, row-major, event pixel (x, y, 1) -> RGB pixel.

#include <filesystem>
#include <string>
#include <string_view>

#include <yaml-cpp/yaml.h>

#include "evfuse/config/document.hpp"
#include "evfuse/core/result.hpp"
#include "evfuse/geometry/transform.hpp"

namespace evfuse::geometry {

/// @brief Reads `key`: 9 numbers, row-major. Throws config::ConfigError ("expected 9 numbers,
/// got N") for another count.
cv::Matx33d matrix_from_yaml(const config::Node& n, std::string_view key);
/// @brief Reads `key`: "affine" or "homography". Throws config::ConfigError otherwise.
TransformModel model_from_yaml(const config::Node& n, std::string_view key);
/// @brief Reads `transform` and the model under `model_key` ("model" in a calibration result,
/// "transform_model" in calibration_gt.yaml). Throws config::ConfigError.
EventToRgb event_to_rgb_from_yaml(const config::Node& n, std::string_view model_key = "model");
/// @brief Reads `transform` and `model`, or `transform_model` when the file has no `model`,
/// from the root of a calibration result or a calibration_gt.yaml.
Result<EventToRgb> read_event_to_rgb_yaml(const std::filesystem::path& path);

/// @brief Emits `key: [m00, m01, ..., m22]` (a flow sequence, the emitter's precision).
void emit_matrix(YAML::Emitter& y, std::string_view key, const cv::Matx33d& m);
/// @brief Emits `model: <model>` then `transform: [...]` into the current map.
void emit_event_to_rgb(YAML::Emitter& y, const EventToRgb& t);
/// @brief `[m00, m01, ..., m22]` with the shortest decimals that read back as the same doubles
/// (the matrices of calibration_gt.yaml).
std::string matrix_flow_text(const cv::Matx33d& m);

}  // namespace evfuse::geometry
