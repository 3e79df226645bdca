#pragma once
/// @file
/// @brief Alignment of event frames and event coordinates into the RGB image geometry:
/// undistortion with the event camera's intrinsics, then a 3x3 extrinsic transform (affine or
/// homography) from undistorted event pixels to RGB pixels.
///
/// Pixel convention (OpenCV's): integer coordinates are pixel centres.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/config/issues.hpp"
#include "evfuse/core/event.hpp"

namespace evfuse::events {

/// @brief Warps event frames (sensor-sized) into the RGB image and maps event pixels.
///
/// The forward model of one event pixel p (distorted, as the sensor reports it) is
///   p_u = undistort(p; K, D)       (OpenCV model, pixel coordinates of K),
///   q ~ H * (p_u.x, p_u.y, 1)^T    (dehomogenised; q is the RGB pixel).
/// warp() inverts it per RGB pixel and samples the event frame with nearest neighbour, so the
/// polarity values 0/127/255 (or any value) are copied exactly; RGB pixels that map outside
/// the event sensor or behind the transform's horizon get the fill value.
class EventAligner {
 public:
  /// @brief Configuration; keys are reported under "alignment.".
  struct Params {
    SensorSize event_size{640, 480};
    cv::Size rgb_size{1920, 1200};
    cv::Matx33d camera_matrix = cv::Matx33d::eye();  ///< Event camera K.
    std::vector<double> distortion;  ///< OpenCV coefficients (4, 5, 8, 12 or 14); empty = none.
    cv::Matx33d transform = cv::Matx33d::eye();  ///< Undistorted event pixel -> RGB pixel.
    double fill = 127.0;                         ///< Value of unmapped RGB pixels.

    /// @brief Checks sizes, an invertible K with positive focal lengths, a supported number of
    /// distortion coefficients and the transform (geometry::check_transform() as a homography:
    /// finite, invertible, the event image in front of its horizon).
    config::Issues validate() const;
  };

  /// @brief Builds the per-pixel maps; `params` must validate.
  explicit EventAligner(const Params& params);

  /// @brief Warps a sensor-sized frame (any type, e.g. CV_8UC1 or CV_32FC1) into an RGB-sized
  /// frame `out`, nearest neighbour, unmapped pixels = params().fill.
  void warp(const cv::Mat& event_frame, cv::Mat& out) const;
  /// @brief As warp(event_frame, out) with an explicit fill value (e.g. 0 for time surfaces).
  void warp(const cv::Mat& event_frame, cv::Mat& out, double fill) const;
  /// @brief Undistorts a sensor-sized frame in the event geometry (nearest neighbour, K kept).
  void undistort(const cv::Mat& event_frame, cv::Mat& out) const;

  /// @brief RGB pixel of a (sub-)pixel position of the event sensor; nullopt when it maps
  /// behind the transform's horizon (w <= 0). The result may lie outside the RGB image.
  std::optional<cv::Point2d> map_point(cv::Point2d event_pixel) const;
  /// @brief RGB pixel of an event's pixel, from a precomputed table; nullopt as map_point() and
  /// for off-sensor events.
  std::optional<cv::Point2f> map_event(const Event& e) const;
  /// @brief Maps every event into `out` (resized to in.size()); unmappable ones become NaN.
  void map_events(std::span<const Event> in, std::vector<cv::Point2f>& out) const;
  /// @brief The configuration in use.
  const Params& params() const noexcept { return params_; }

 private:
  cv::Mat build_map(cv::Size out_size, const cv::Matx33d& out_to_undistorted) const;

  Params params_;
  cv::Mat warp_map_;                    // CV_16SC2, per RGB pixel: source event pixel or (-1, -1)
  cv::Mat undistort_map_;               // CV_16SC2, per event pixel: source event pixel or (-1, -1)
  std::vector<cv::Point2f> event_lut_;  // per event pixel: RGB position (NaN if unmappable)
};

}  // namespace evfuse::events
