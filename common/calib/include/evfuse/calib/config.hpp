#pragma once
/// @file
/// @brief YAML of the calibration: CalibrationParams from deploy/config/calibration_algorithm.yaml
/// (every key required, unknown keys are errors), the result file written by `evfuse calibrate`,
/// and the ground-truth files read by `evfuse calibrate --eval`.

#include <filesystem>
#include <vector>

#include "evfuse/calib/pipeline.hpp"
#include "evfuse/calib/transform.hpp"
#include "evfuse/config/document.hpp"
#include "evfuse/core/result.hpp"

namespace evfuse::calib {

/// @brief The `calibration:` map of deploy/config/calibration_algorithm.yaml (see that file for
/// keys and units). Throws config::ConfigError for a missing key, a wrong type or an unknown name.
CalibrationParams calibration_from_yaml(const config::Node& n);

/// @brief The file's root: `calibration:` only.
struct CalibrationConfig {
  CalibrationParams params;
  /// @brief Reads the root map.
  static CalibrationConfig from_yaml(const config::Node& root);
  /// @brief CalibrationParams::validate().
  config::Issues validate() const { return params.validate(); }
};

/// @brief Writes the result YAML (format evfuse.calibration.v1): `status`, `message`, and when
/// the status is ok `transform` (9 numbers row-major, event px -> RGB px), `model`,
/// `reprojection_error_px`, `pairs_used`, `frames_used` and diagnostics. A failed calibration
/// writes its best matrix, if any, only as `rejected_transform`. `source` names the writer.
/// Written atomically (write_file_atomically()).
Status write_result_yaml(const std::filesystem::path& path, const CalibrationResult& r,
                         cv::Size event_size, cv::Size rgb_size,
                         std::string_view source = "evfuse calibrate");

/// @brief Reads `transform` (9 numbers) from a YAML file (calibration_gt.yaml or a result).
Result<Mat3> read_transform_yaml(const std::filesystem::path& path);
/// @brief Reads manual correspondences: `points:` a list of {event: [x, y], rgb: [x, y]}.
Result<std::vector<PointPair>> read_points_yaml(const std::filesystem::path& path);
/// @brief True when the file has a `points` key (else a `transform` is expected).
Result<bool> is_points_yaml(const std::filesystem::path& path);

}  // namespace evfuse::calib
