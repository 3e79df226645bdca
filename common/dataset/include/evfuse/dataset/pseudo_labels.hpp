#pragma once
/// @file
/// @brief Pseudo-labels as the TUMTraf Event paper makes them: RGB detections above a confidence
/// become L-RGB; those whose box moves (share of motion-mask pixels) are mapped into the event
/// view with the inverse of the extrinsic transform and clipped to the sensor: L-EB.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/config/issues.hpp"
#include "evfuse/core/detection.hpp"
#include "evfuse/core/event.hpp"

namespace evfuse::dataset {

/// @brief One pseudo-label; the box is in the pixels of its view (RGB or event sensor).
struct PseudoLabel {
  std::uint32_t class_id = 0;
  float score = 0;              ///< The RGB detector's score.
  Box box;                      ///< Top-left corner and size.
  bool moving = false;          ///< motion_fraction >= moving_fraction.
  double motion_fraction = 0;   ///< Share of motion-mask pixels inside the RGB box.
  std::uint32_t rgb_index = 0;  ///< Index of its L-RGB label in the same frame (L-EB only).
};

/// @brief L-RGB and L-EB of one frame.
struct FrameLabels {
  std::vector<PseudoLabel> rgb;  ///< RGB pixels, by descending score.
  std::vector<PseudoLabel> eb;   ///< Event pixels, moving objects visible to the event camera.
};

/// @brief Settings (keys under `label.`).
struct PseudoLabelParams {
  float min_score = 0.80f;            ///< L-RGB: detections with score >= this (paper: 0.80).
  double moving_fraction = 0.1;       ///< Motion-mask share inside a box that makes it moving.
  double min_visible_fraction = 0.2;  ///< L-EB: share of the mapped box that must lie on the
                                      ///< event sensor (else the object is out of its view).
  /// @brief Ranges: min_score in (0, 1], fractions in [0, 1].
  config::Issues validate() const;
};

/// @brief The axis-aligned hull of `box` (RGB pixels) mapped by `rgb_to_event` (its corners,
/// with the homogeneous division), clipped to the sensor; nullopt when a corner maps behind
/// the transform's horizon, or less than `min_visible` of the hull's area lies on the sensor.
std::optional<Box> map_box(const Box& box, const cv::Matx33d& rgb_to_event, SensorSize sensor,
                           double min_visible);

/// @brief Share of a grid of the event sensor's pixels (every 4th) that `event_to_rgb` maps into
/// an RGB image of `rgb_size`: 0 when the event view lies outside the image.
double event_view_overlap(const cv::Matx33d& event_to_rgb, SensorSize sensor, cv::Size rgb_size);

/// @brief Number of pixels of `frame` (CV_8UC1) inside `box` (clipped) that differ from
/// `background` (polarity frames: 127 = no event).
int active_pixels(const cv::Mat& frame, const Box& box, int background = 127);

/// @brief Makes a frame's L-RGB and L-EB from its detections and motion mask.
class PseudoLabeler {
 public:
  /// @brief `event_to_rgb`: the extrinsic transform (event px -> RGB px), invertible.
  PseudoLabeler(const PseudoLabelParams& params, const cv::Matx33d& event_to_rgb,
                SensorSize sensor);

  /// @brief L-RGB = detections with score >= min_score (each with its motion share in `mask`,
  /// CV_8UC1 in RGB pixels; an empty mask: nothing moves); L-EB = the moving ones mapped into the
  /// event view (map_box()).
  FrameLabels process(std::span<const Detection> detections, const cv::Mat& mask) const;

  const PseudoLabelParams& params() const { return params_; }

 private:
  PseudoLabelParams params_;
  cv::Matx33d rgb_to_event_;
  SensorSize sensor_;
};

}  // namespace evfuse::dataset
