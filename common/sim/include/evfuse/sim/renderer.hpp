#pragma once
/// @file
/// @brief Renders a Scene at a time t into linear intensity for one camera view, directly in that
/// camera's pixels (no warping between cameras): the RGB camera in BGR, the event camera in grey.
///
/// Light model: intensity = reflectance x illumination + emission. Illumination = ambient (sun by
/// day) + street-light pools x flicker(t) (night-lit) + headlight beams (night); by day,
/// objects (and trees) cast shadows (illumination x 0.45) that move with them. Every shape is
/// rasterised with sub-pixel accuracy (raster.hpp), so both views show the same scene state.

#include <opencv2/core.hpp>

#include "evfuse/sim/geometry.hpp"
#include "evfuse/sim/scene.hpp"

namespace evfuse::sim {

/// @brief A camera of the rig: world -> image homography, image size and colour.
struct View {
  Mat3 world_to_image = Mat3::eye();
  cv::Size size{640, 480};
  int channels = 1;  ///< 3 = BGR (RGB camera), 1 = grey (event camera).
};

/// @brief Renders one view of one scene. Keeps the static layers (ground reflectance with its
/// texture, street-light pools) of the view; render() is then cheap enough for 1 ms steps.
class Renderer {
 public:
  /// @brief Precomputes the static layers. `scene` must outlive the renderer.
  Renderer(const Scene& scene, const View& view);

  /// @brief Linear intensity (CV_32FC1 or CV_32FC3, the view's size) at t seconds, with the
  /// camera shifted by `shake` pixels (image-space translation; (0, 0) = nominal view).
  void render(double t, cv::Point2d shake, cv::Mat& out);

  /// @brief The homography used for a given shake.
  Mat3 world_to_image(cv::Point2d shake) const;
  /// @brief The view.
  const View& view() const noexcept { return view_; }

 private:
  template <int C>
  void render_impl(double t, cv::Point2d shake, cv::Mat& out);
  void select_layers(cv::Point2d shake);

  const Scene& scene_;
  View view_;
  cv::Mat albedo_, pools_;  // static layers, nominal view (pools_ empty: no lights)
  cv::Mat albedo_shaken_, pools_shaken_;
  const cv::Mat* albedo_now_ = nullptr;
  const cv::Mat* pools_now_ = nullptr;
};

/// @brief Smooth value noise in [-1, 1] at a world point (cm), cell size `cell` cm; a pure
/// function of (x, y, cell, seed).
float value_noise(double x, double y, double cell, std::uint64_t seed);

}  // namespace evfuse::sim
