#include "evfuse/sim/geometry.hpp"

#include <cmath>
#include <sstream>

namespace evfuse::sim {

std::optional<TransformModel> parse_transform_model(std::string_view text) {
  if (text == "affine") return TransformModel::kAffine;
  if (text == "homography") return TransformModel::kHomography;
  return std::nullopt;
}

std::string_view to_string(TransformModel model) {
  return model == TransformModel::kAffine ? "affine" : "homography";
}

cv::Point2d project(const Mat3& h, cv::Point2d p) {
  const double w = h(2, 0) * p.x + h(2, 1) * p.y + h(2, 2);
  return {(h(0, 0) * p.x + h(0, 1) * p.y + h(0, 2)) / w,
          (h(1, 0) * p.x + h(1, 1) * p.y + h(1, 2)) / w};
}

std::vector<cv::Point2d> project(const Mat3& h, const std::vector<cv::Point2d>& pts) {
  std::vector<cv::Point2d> out;
  out.reserve(pts.size());
  for (const auto& p : pts) out.push_back(project(h, p));
  return out;
}

Result<Mat3> parse_transform(const std::string& text) {
  std::string s = text;
  for (char& c : s) {
    if (c == ',' || c == ';' || c == '[' || c == ']') c = ' ';
  }
  std::istringstream in(s);
  std::vector<double> v;
  std::string token;
  while (in >> token) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(token, &used));
      if (used != token.size()) throw std::invalid_argument(token);
    } catch (const std::exception&) {
      return Error{"transform: '" + token + "' is not a number (expected 9 numbers, row-major)"};
    }
  }
  if (v.size() != 9) {
    return Error{"transform: expected 9 numbers (row-major 3x3), got " + std::to_string(v.size())};
  }
  Mat3 m;
  for (int i = 0; i < 9; ++i) m.val[i] = v[static_cast<std::size_t>(i)];
  return m;
}

Status check_transform(const Mat3& t, TransformModel model, cv::Size event_size) {
  for (double v : t.val) {
    if (!std::isfinite(v)) return Error{"transform: every entry must be finite"};
  }
  if (std::abs(cv::determinant(t)) < 1e-12) return Error{"transform: not invertible"};
  if (model == TransformModel::kAffine &&
      (std::abs(t(2, 0)) > 1e-12 || std::abs(t(2, 1)) > 1e-12 || std::abs(t(2, 2) - 1) > 1e-12)) {
    return Error{"transform: an affine transform needs the last row 0 0 1"};
  }
  const double w = event_size.width - 1.0;
  const double h = event_size.height - 1.0;
  for (const cv::Point2d c : {cv::Point2d{0, 0}, {w, 0}, {0, h}, {w, h}}) {
    const double den = t(2, 0) * c.x + t(2, 1) * c.y + t(2, 2);
    if (!(den * t(2, 2) > 0)) {
      return Error{"transform: the event image crosses the horizon of the transform"};
    }
  }
  return {};
}

Mat3 default_event_to_rgb(cv::Size event_size, cv::Size rgb_size, TransformModel model,
                          double fill) {
  const double ew = event_size.width;
  const double eh = event_size.height;
  const double s = fill * std::min(rgb_size.width / ew, rgb_size.height / eh);
  const double a = 0.7 * CV_PI / 180.0;
  const Mat3 centre_event(1, 0, -(ew - 1) / 2, 0, 1, -(eh - 1) / 2, 0, 0, 1);
  Mat3 perspective = Mat3::eye();
  if (model == TransformModel::kHomography) {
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
