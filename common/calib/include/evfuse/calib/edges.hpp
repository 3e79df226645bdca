#pragma once
/// @file
/// @brief Edge points of the two modalities (paper, "Targetless calibration", steps 1 and 2):
/// event edges from a short window of events, RGB moving edges from the motion mask and Canny,
/// and the RGB camera shake relative to a reference frame (for stabilising the RGB points).

#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/config/issues.hpp"
#include "evfuse/core/event.hpp"
#include "evfuse/core/time.hpp"
#include "evfuse/vision/motion.hpp"

namespace evfuse::calib {

/// @brief An edge mask (CV_8UC1, 255 = edge) and its points, subsampled to a budget.
struct EdgeImage {
  cv::Mat mask;
  std::vector<cv::Point2f> points;  ///< Pixel centres; at most the budget, spread evenly.
  std::size_t total = 0;            ///< Edge pixels before subsampling.
};

/// @brief Removes 8-connected components smaller than `min_px` from a 0/255 mask in place.
void drop_small_components(cv::Mat& mask, int min_px);

/// @brief Collects the non-zero pixels of `mask`; when there are more than `budget` (> 0),
/// keeps an evenly strided subset (deterministic).
void mask_points(const cv::Mat& mask, std::size_t budget, EdgeImage& out);

/// @brief Event edges: binary image of the events in [t - window, t] (polarity ignored),
/// 3x3 dilation, 3x3 median, then edge enhancement by hit-miss transforms.
///
/// Enhancement: the four 3x3 structuring elements K_verti, K_horiz, K_diag1, K_diag2 are
/// 3-pixel line segments (centre column, centre row, main and anti diagonal; all "hit", no
/// "miss" cells); the hit-miss of the binary image with each keeps the pixels lying on such a
/// segment. E = K_verti + K_horiz + K_diag1 + K_diag2 (per pixel, 0..4); an edge pixel has
/// E >= min_votes. With enhance = false the median image is the edge image.
class EventEdgeExtractor {
 public:
  /// @brief Settings; keys are reported under "event_edges.".
  struct Params {
    Microseconds window{5'000};  ///< Paper: 5 ms before the RGB frame time.
    bool enhance = true;         ///< Hit-miss edge enhancement.
    int min_votes = 2;           ///< E >= this (1..4).
    int max_points = 1500;       ///< Point budget per frame.
    int min_component_px = 15;   ///< Edge components (8-connected) smaller than this are
                                 ///< dropped (isolated noise events); 0 = keep all.

    /// @brief window > 0, min_votes in [1, 4], max_points >= 1, min_component_px >= 0.
    config::Issues validate() const;
  };

  /// @brief Builds the extractor; `params` must validate (throws std::invalid_argument).
  explicit EventEdgeExtractor(const Params& params);
  /// @brief Edges of the time-sorted `events` at frame time `t`.
  EdgeImage process(std::span<const Event> sorted, SensorSize sensor, Microseconds t) const;
  /// @brief Edge enhancement of a binary (0/255) image (see the class comment).
  void enhance(const cv::Mat& binary, cv::Mat& edges) const;

 private:
  Params params_;
};

/// @brief RGB moving edges: the motion pipeline (three-frame difference T = 10, camera-motion
/// rejection by Shi-Tomasi + pyramidal LK with C = 0.5 px, KNN background subtraction), its
/// mask dilated, ANDed with the Canny edges of the middle frame of the three: the three-frame
/// AND (|I_t - I_t-1| > T and |I_t-1 - I_t-2| > T) lies on the edges of frame t-1, so the
/// edges returned by the call for frame t belong to the previous frame.
class RgbEdgeExtractor {
 public:
  /// @brief Settings; keys are reported under "rgb_edges.".
  struct Params {
    vision::MotionPipeline::Params motion;  ///< Mask pipeline (keys "motion.").
    double canny_low = 50;                  ///< Canny hysteresis thresholds (grey levels).
    double canny_high = 150;
    int blur_kernel = 3;    ///< Gaussian blur before Canny: 0/1 = off, else odd.
    int mask_dilate = 5;    ///< Dilation of the motion mask before the AND (odd, 1 = off).
    int max_points = 1500;  ///< Point budget per frame.

    /// @brief Ranges of every field (and of the motion pipeline).
    config::Issues validate() const;
  };

  /// @brief Builds the extractor; `params` must validate (throws std::invalid_argument).
  explicit RgbEdgeExtractor(const Params& params);
  /// @brief Feeds the next frame (BGR or grey); returns the moving edges of the previous frame.
  /// `ready` is false until the motion pipeline has enough history (then `out` is empty).
  EdgeImage process(const cv::Mat& frame, bool& ready);
  /// @brief The last motion mask.
  const cv::Mat& motion_mask() const noexcept { return mask_; }
  /// @brief Forgets the history.
  void reset();

 private:
  Params params_;
  vision::MotionPipeline motion_;
  cv::Mat gray_, prev_gray_, blurred_, canny_, mask_;
};

/// @brief RGB camera shake: the shift of each frame relative to a reference frame, from
/// Shi-Tomasi corners tracked by pyramidal LK (moving objects rejected by the median + C rule).
class ShakeEstimator {
 public:
  /// @brief Settings; keys are reported under "stabilise.".
  struct Params {
    bool enabled = true;
    vision::CameraMotionRejector::Params camera;  ///< Tracker (keys "camera_motion.").

    /// @brief The tracker's ranges.
    config::Issues validate() const;
  };

  /// @brief Builds the estimator; `params` must validate (throws std::invalid_argument).
  explicit ShakeEstimator(const Params& params);
  /// @brief Shift (px) that moves reference content to its place in `gray`; the first call
  /// sets the reference and returns (0, 0). `valid` is false when tracking failed (shift 0).
  cv::Point2d process(const cv::Mat& gray, bool& valid);

 private:
  Params params_;
  vision::CameraMotionRejector rejector_;
  cv::Mat reference_;
};

}  // namespace evfuse::calib
