#include "evfuse/geometry/transform.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace evfuse::geometry {

std::optional<TransformModel> parse_transform_model(std::string_view text) {
  if (text == "affine") return TransformModel::kAffine;
  if (text == "homography") return TransformModel::kHomography;
  return std::nullopt;
}

std::string_view to_string(TransformModel model) {
  return model == TransformModel::kAffine ? "affine" : "homography";
}

cv::Point2d apply(const cv::Matx33d& m, cv::Point2d p) {
  const double w = m(2, 0) * p.x + m(2, 1) * p.y + m(2, 2);
  return {(m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2)) / w,
          (m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2)) / w};
}

std::vector<cv::Point2d> apply(const cv::Matx33d& m, const std::vector<cv::Point2d>& pts) {
  std::vector<cv::Point2d> out;
  out.reserve(pts.size());
  for (const auto& p : pts) out.push_back(apply(m, p));
  return out;
}

Result<cv::Matx33d> parse_matrix(const std::string& text) {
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
      return Error{"'" + token + "' is not a number (expected 9 numbers, row-major)"};
    }
  }
  if (v.size() != 9) {
    return Error{"expected 9 numbers (row-major 3x3), got " + std::to_string(v.size())};
  }
  cv::Matx33d m;
  for (int i = 0; i < 9; ++i) m.val[i] = v[static_cast<std::size_t>(i)];
  return m;
}

Status check_invertible(const cv::Matx33d& m) {
  for (double v : m.val) {
    if (!std::isfinite(v)) return Error{"every entry must be finite"};
  }
  if (std::abs(cv::determinant(m)) < 1e-12) return Error{"not invertible"};
  return {};
}

Status check_transform(const cv::Matx33d& m, TransformModel model, cv::Size event_size) {
  if (Status st = check_invertible(m); !st) return st;
  if (model == TransformModel::kAffine &&
      (std::abs(m(2, 0)) > 1e-12 || std::abs(m(2, 1)) > 1e-12 || std::abs(m(2, 2) - 1) > 1e-12)) {
    return Error{"an affine transform needs the last row 0 0 1"};
  }
  // The denominator is linear in (x, y): its sign at the four corners bounds it over the image.
  const double w = event_size.width - 1.0;
  const double h = event_size.height - 1.0;
  for (const cv::Point2d c : {cv::Point2d{0, 0}, {w, 0}, {0, h}, {w, h}}) {
    const double den = m(2, 0) * c.x + m(2, 1) * c.y + m(2, 2);
    if (!(den * m(2, 2) > 0)) return Error{"the event image crosses the horizon of the transform"};
  }
  return {};
}

EventToRgb EventToRgb::inverse() const {
  if (model_ == TransformModel::kAffine) {
    // [A t; 0 1]^-1 = [A^-1, -A^-1 t; 0 1], with an exact last row.
    const cv::Matx22d a(matrix_(0, 0), matrix_(0, 1), matrix_(1, 0), matrix_(1, 1));
    const cv::Matx22d ai = a.inv();
    const cv::Vec2d t = -(ai * cv::Vec2d(matrix_(0, 2), matrix_(1, 2)));
    return {model_, cv::Matx33d(ai(0, 0), ai(0, 1), t[0], ai(1, 0), ai(1, 1), t[1], 0, 0, 1)};
  }
  return {model_, matrix_.inv()};
}

}  // namespace evfuse::geometry
