#include "evfuse/dataset/pseudo_labels.hpp"

#include <algorithm>
#include <cmath>

#include "evfuse/fusion/slf.hpp"

namespace evfuse::dataset {

config::Issues PseudoLabelParams::validate() const {
  config::Issues issues;
  if (!(min_score > 0 && min_score <= 1)) {
    issues.push_back(
        {"label.conf", "expected a score in (0, 1], got " + std::to_string(min_score)});
  }
  config::require_range(issues, "label.moving_fraction", moving_fraction, 0, 1);
  config::require_range(issues, "label.min_visible_fraction", min_visible_fraction, 0, 1);
  return issues;
}

std::optional<Box> map_box(const Box& box, const cv::Matx33d& rgb_to_event, SensorSize sensor,
                           double min_visible) {
  const double xs[] = {box.x, box.x + box.width};
  const double ys[] = {box.y, box.y + box.height};
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  for (double x : xs) {
    for (double y : ys) {
      const cv::Vec3d p = rgb_to_event * cv::Vec3d(x, y, 1);
      if (!(p[2] > 0)) return std::nullopt;
      x0 = std::min(x0, p[0] / p[2]);
      x1 = std::max(x1, p[0] / p[2]);
      y0 = std::min(y0, p[1] / p[2]);
      y1 = std::max(y1, p[1] / p[2]);
    }
  }
  const double area = (x1 - x0) * (y1 - y0);
  const double cx0 = std::max(x0, 0.0), cy0 = std::max(y0, 0.0);
  const double cx1 = std::min(x1, double(sensor.width)), cy1 = std::min(y1, double(sensor.height));
  if (!(area > 0) || cx1 <= cx0 || cy1 <= cy0) return std::nullopt;
  if ((cx1 - cx0) * (cy1 - cy0) < min_visible * area) return std::nullopt;
  return Box{float(cx0), float(cy0), float(cx1 - cx0), float(cy1 - cy0)};
}

double event_view_overlap(const cv::Matx33d& event_to_rgb, SensorSize sensor, cv::Size rgb_size) {
  std::size_t inside = 0, total = 0;
  for (int y = 0; y < sensor.height; y += 4) {
    for (int x = 0; x < sensor.width; x += 4) {
      ++total;
      const cv::Vec3d p = event_to_rgb * cv::Vec3d(x + 0.5, y + 0.5, 1);
      if (!(p[2] > 0)) continue;
      const double u = p[0] / p[2], v = p[1] / p[2];
      if (u >= 0 && v >= 0 && u < rgb_size.width && v < rgb_size.height) ++inside;
    }
  }
  return total == 0 ? 0.0 : double(inside) / double(total);
}

int active_pixels(const cv::Mat& frame, const Box& box, int background) {
  const int x0 = std::max(0, int(std::floor(box.x)));
  const int y0 = std::max(0, int(std::floor(box.y)));
  const int x1 = std::min(frame.cols, int(std::ceil(box.x + box.width)));
  const int y1 = std::min(frame.rows, int(std::ceil(box.y + box.height)));
  if (frame.empty() || x1 <= x0 || y1 <= y0) return 0;
  int n = 0;
  for (int y = y0; y < y1; ++y) {
    const std::uint8_t* row = frame.ptr<std::uint8_t>(y);
    for (int x = x0; x < x1; ++x) n += row[x] != background;
  }
  return n;
}

PseudoLabeler::PseudoLabeler(const PseudoLabelParams& params, const cv::Matx33d& event_to_rgb,
                             SensorSize sensor)
    : params_(params), rgb_to_event_(event_to_rgb.inv()), sensor_(sensor) {}

FrameLabels PseudoLabeler::process(std::span<const Detection> detections,
                                   const cv::Mat& mask) const {
  FrameLabels out;
  for (const Detection& d : detections) {
    if (d.score < params_.min_score) continue;
    PseudoLabel l{d.class_id, d.score, d.box, false, 0.0, 0};
    l.motion_fraction = mask.empty() ? 0.0 : fusion::mask_fraction(mask, d.box);
    l.moving = !mask.empty() && l.motion_fraction >= params_.moving_fraction;
    out.rgb.push_back(l);
  }
  std::stable_sort(out.rgb.begin(), out.rgb.end(),
                   [](const PseudoLabel& a, const PseudoLabel& b) { return a.score > b.score; });
  for (std::size_t i = 0; i < out.rgb.size(); ++i) {
    const PseudoLabel& l = out.rgb[i];
    if (!l.moving) continue;
    const auto box = map_box(l.box, rgb_to_event_, sensor_, params_.min_visible_fraction);
    if (!box) continue;
    PseudoLabel e = l;
    e.box = *box;
    e.rgb_index = static_cast<std::uint32_t>(i);
    out.eb.push_back(e);
  }
  return out;
}

}  // namespace evfuse::dataset
