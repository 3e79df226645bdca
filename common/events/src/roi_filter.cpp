#include "evfuse/events/roi_filter.hpp"

#include <algorithm>
#include <string>

#include "evfuse/events/filter.hpp"
#include "params_util.hpp"

namespace evfuse::events {

config::Issues RoiFilter::Params::validate() const {
  config::Issues issues;
  detail::require_sensor(issues, "roi.sensor", sensor);
  for (std::size_t i = 0; i < rects.size(); ++i) {
    const std::string key = "roi.rects[" + std::to_string(i) + "]";
    if (rects[i].width <= 0) issues.push_back({key + ".width", "expected a width > 0"});
    if (rects[i].height <= 0) issues.push_back({key + ".height", "expected a height > 0"});
  }
  return issues;
}

RoiFilter::RoiFilter(const Params& params) : params_(params) {
  detail::throw_if_invalid(params_.validate());
  const int w = params_.sensor.width;
  const int h = params_.sensor.height;
  const bool keep_inside = params_.mode == Mode::kKeepInside;
  keep_.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), keep_inside ? 0 : 1);
  for (const PixelRect& r : params_.rects) {
    const int x0 = std::clamp(r.x, 0, w);
    const int x1 = std::clamp(r.x + r.width, 0, w);
    const int y0 = std::clamp(r.y, 0, h);
    const int y1 = std::clamp(r.y + r.height, 0, h);
    for (int y = y0; y < y1; ++y) {
      auto* row = keep_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
      std::fill(row + x0, row + x1, keep_inside ? 1 : 0);
    }
  }
}

bool RoiFilter::keeps(std::uint16_t x, std::uint16_t y) const noexcept {
  if (x >= params_.sensor.width || y >= params_.sensor.height) return false;
  return keep_[static_cast<std::size_t>(y) * params_.sensor.width + x] != 0;
}

std::size_t RoiFilter::process(std::span<const Event> in, std::vector<Event>& out) {
  const std::size_t before = out.size();
  const SensorSize sensor = params_.sensor;
  const std::uint8_t* const keep = keep_.data();
  for (const Event& e : in) {
    if (!on_sensor(e, sensor)) continue;
    if (keep[static_cast<std::size_t>(e.y) * sensor.width + e.x] != 0) out.push_back(e);
  }
  return out.size() - before;
}

}  // namespace evfuse::events
