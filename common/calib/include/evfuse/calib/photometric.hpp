#pragma once
/// @file
/// @brief Photometric refinement of the event -> RGB transform: the accumulated signed event
/// image of the interval between two RGB frames is aligned with the RGB log-intensity change
/// over the same interval, warped by the transform (Gauss-Newton, coarse to fine, summed over
/// many intervals).
///
/// Model: for interval k, E_k(x) = sum of event polarities (+1 ON, -1 OFF) at event pixel x in
/// (t_{k-1}, t_k]; D_k(u) = L_k(u) - L_{k-1}(u), L = log(linear grey + log_eps) of the
/// stabilised RGB frames. A contrast threshold C turns one into the other: E_k(x) ~ g_k
/// D_k(T(x)). The refiner minimises sum_k sum_x (G_s * E_k(x) - g_k (G_{s'} * D_k)(T(x)))^2,
/// G_s a Gaussian of sigma s event px and s' = s times the transform's scale in RGB px, over
/// T (6 or 8 parameters) and the gains g_k (closed form), for each s of `sigmas_px` in turn.
/// Minimising over g_k makes the cost 1 - rho^2 (rho = uncentred correlation), so neither C nor
/// the RGB gain need to be known.

#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/calib/transform.hpp"
#include "evfuse/config/issues.hpp"

namespace evfuse::calib {

/// @brief One interval between two RGB frames.
struct PhotometricInterval {
  cv::Mat events;      ///< CV_32FC1, event sensor size: signed polarity sums.
  cv::Mat rgb_change;  ///< CV_32FC1: stabilised L_k - L_{k-1}, RGB size times rgb_scale.
};

/// @brief Gauss-Newton photometric alignment (see the file comment).
class PhotometricRefiner {
 public:
  /// @brief Settings; keys are reported under "photometric.".
  struct Params {
    bool enabled = true;
    std::vector<double> sigmas_px{6.0, 3.0, 1.5, 0.8};  ///< Coarse to fine, event px.
    int iterations = 12;                                ///< Gauss-Newton iterations per level.
    double rgb_scale = 0.5;           ///< RGB log images are resized by this (0, 1].
    double gamma = 2.2;               ///< RGB values are linearised with (v / 255)^gamma.
    double log_eps = 0.005;           ///< L = log(linear + log_eps).
    int max_intervals = 20;           ///< Intervals used (evenly spread over the recording).
    int min_intervals = 3;            ///< Fewer: the stage is skipped.
    double hot_pixel_fraction = 0.5;  ///< Event pixels active in more intervals are ignored.
    double max_change_px = 25;        ///< Larger mean change from the start: result rejected.
    double min_correlation = 0.3;     ///< Lower final correlation: result rejected.
    double tolerance_px = 0.002;      ///< A level stops when no point moves more than this.

    /// @brief Ranges.
    config::Issues validate() const;
  };

  /// @brief The outcome.
  struct Result {
    bool ran = false;              ///< Enough intervals to run.
    bool accepted = false;         ///< The refined transform passed the checks.
    Mat3 transform = Mat3::eye();  ///< Refined (even when rejected; see `reason`).
    double correlation_start = 0;  ///< rho at the finest level, initial transform.
    double correlation_final = 0;  ///< rho at the finest level, refined transform.
    double change_px = 0;          ///< Mean change over the event image.
    int intervals = 0;
    int iterations = 0;  ///< Over all levels.
    std::string reason;  ///< Why it did not run or was rejected ("" when accepted).
  };

  /// @brief Builds the refiner; `params` must validate (throws std::invalid_argument).
  explicit PhotometricRefiner(const Params& params);

  /// @brief L of a BGR (or grey) 8-bit frame, resized by rgb_scale (INTER_AREA), CV_32FC1.
  void log_image(const cv::Mat& frame, cv::Mat& out) const;
  /// @brief Warps a log image by the shake `shift` (full-resolution px: content of the nominal
  /// view appears at u + shift) back onto the nominal view (bilinear, border replicated).
  void unshake(const cv::Mat& log_img, cv::Point2d shift, cv::Mat& out) const;
  /// @brief Refines `initial` (event px -> full-resolution RGB px).
  Result process(geometry::TransformModel model, const std::vector<PhotometricInterval>& intervals,
                 const Mat3& initial, cv::Size event_size) const;
  /// @brief The configuration in use.
  const Params& params() const noexcept { return params_; }

 private:
  Params params_;
};

}  // namespace evfuse::calib
