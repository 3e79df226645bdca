#include "evfuse/sim/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace evfuse::sim {

Mat3 default_event_to_rgb(cv::Size event_size, cv::Size rgb_size, geometry::TransformModel model,
                          double fill) {
  const double ew = event_size.width;
  const double eh = event_size.height;
  const double s = fill * std::min(rgb_size.width / ew, rgb_size.height / eh);
  const double a = 0.7 * CV_PI / 180.0;
  const Mat3 centre_event(1, 0, -(ew - 1) / 2, 0, 1, -(eh - 1) / 2, 0, 0, 1);
  Mat3 perspective = Mat3::eye();
  if (model == geometry::TransformModel::kHomography) {
    perspective(2, 0) = 2e-5 * 640.0 / ew;
    perspective(2, 1) = -1.2e-5 * 480.0 / eh;
  }
  const Mat3 rotate_scale(s * std::cos(a), -s * std::sin(a), 0, s * std::sin(a), s * std::cos(a), 0,
                          0, 0, 1);
  const Mat3 place(1, 0, (rgb_size.width - 1) / 2.0 + 0.02 * rgb_size.width, 0, 1,
                   (rgb_size.height - 1) / 2.0 - 0.01 * rgb_size.height, 0, 0, 1);
  Mat3 t = place * rotate_scale * perspective * centre_event;
  return t * (1.0 / t(2, 2));
}

Mat3 default_world_to_rgb(cv::Size rgb_size) {
  const Mat3 nominal(0.32, 0, 959.5, 0, 0.32, 599.5, 0, -2e-5, 1);
  const double a = 4.0 * CV_PI / 180.0;
  const Mat3 rotate(std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1);
  const Mat3 scale(rgb_size.width / 1920.0, 0, 0, 0, rgb_size.height / 1200.0, 0, 0, 0, 1);
  return scale * nominal * rotate;
}

Mat3 translation(double dx, double dy) { return {1, 0, dx, 0, 1, dy, 0, 0, 1}; }

}  // namespace evfuse::sim
