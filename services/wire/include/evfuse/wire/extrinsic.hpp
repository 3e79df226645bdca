#pragma once
/// @file
/// @brief evfuse/calibration/extrinsic samples <-> the domain record of a published calibration.

#include <cstdint>

#include <opencv2/core.hpp>

#include "evfuse/geometry/transform.hpp"
#include "evfuse/msg/ExtrinsicPubSubTypes.h"
#include "evfuse/wire/header.hpp"

namespace evfuse::wire {

/// @brief How a published transform was obtained.
enum class CalibrationQuality : std::uint8_t { kNone, kCoarse, kRefined, kFailed };

/// @brief One calibration as published.
struct Extrinsic {
  Meta meta;
  /// @brief Event px -> RGB px. The wire carries only the matrix: it reads back as affine when its
  /// last row is exactly (0, 0, 1), else as a homography.
  geometry::EventToRgb transform;
  double reprojection_error_px = 0;
  CalibrationQuality quality = CalibrationQuality::kNone;
  std::uint32_t inliers = 0;  ///< point pairs of the final fit
  cv::Size event_size;
  cv::Size rgb_size;
};

/// @brief Fills every field.
void to_msg(const Extrinsic& e, msg::ExtrinsicCalibration& out);
/// @brief Reads a sample; an unknown status reads as kNone.
Extrinsic from_msg(const msg::ExtrinsicCalibration& m);

}  // namespace evfuse::wire
