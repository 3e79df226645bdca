#pragma once
/// @file
/// @brief Planar geometry of the simulated rig: 3x3 homographies world (ground plane, cm) ->
/// image pixels and the default event -> RGB transform (the transform type, its application and
/// checks: evfuse/geometry/transform.hpp).
///
/// Pixel convention (both cameras, every transform here): the centre of pixel (i, j) is at the
/// coordinate (i, j); pixel (i, j) covers [i - 0.5, i + 0.5] x [j - 0.5, j + 0.5].

#include <opencv2/core.hpp>

#include "evfuse/geometry/transform.hpp"

namespace evfuse::sim {

/// @brief A 3x3 projective transform acting on (x, y, 1).
using Mat3 = cv::Matx33d;

/// @brief The default event -> RGB transform: the event image, scaled by
/// fill * min(rgb.w / event.w, rgb.h / event.h), rotated by 0.7 degrees about its centre and
/// shifted by (+2 %, -1 %) of the RGB size from the centre of the RGB image; the homography adds
/// a slight perspective (the scale changes by about 1.3 % across the event image).
/// fill = 1 gives a scale of 2.5 for 640x480 -> 1920x1200, close to the paper's rig.
Mat3 default_event_to_rgb(cv::Size event_size, cv::Size rgb_size, geometry::TransformModel model,
                          double fill);

/// @brief The simulated RGB camera: world (cm, x east, y south, origin at the centre of the
/// intersection) -> RGB pixels. About 0.32 px/cm at 1920x1200 (60 m x 37.5 m in view), the roads
/// turned by 4 degrees against the image axes (so that straight edges do not cross pixel columns
/// all at once), a slight tilt (the far, upper side appears about 4 % smaller); scaled to
/// `rgb_size`.
Mat3 default_world_to_rgb(cv::Size rgb_size);

/// @brief Image-space translation by (dx, dy) pixels (camera shake).
Mat3 translation(double dx, double dy);

}  // namespace evfuse::sim
