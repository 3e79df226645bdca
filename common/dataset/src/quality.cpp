#include "evfuse/dataset/quality.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace evfuse::dataset {

config::Issues QualityParams::validate() const {
  config::Issues issues;
  config::require_range(issues, "quality.min_box_events", min_box_events, 0, 1e9);
  config::require_range(issues, "quality.max_empty_share", max_empty_share, 0, 1);
  config::require_range(issues, "quality.count_window", count_window, 0, 1000);
  config::require_range(issues, "quality.max_count_jump", max_count_jump, 0, 1e9);
  config::require_range(issues, "quality.max_count_jump_ratio", max_count_jump_ratio, 0, 1e9);
  return issues;
}

std::optional<std::string> QualityFilter::empty_boxes(const FrameQuality& f) const {
  if (f.eb_box_events.empty()) return std::nullopt;
  const auto empty = std::count_if(f.eb_box_events.begin(), f.eb_box_events.end(),
                                   [&](int n) { return n < params_.min_box_events; });
  if (double(empty) <= params_.max_empty_share * double(f.eb_box_events.size())) {
    return std::nullopt;
  }
  return std::to_string(empty) + " of " + std::to_string(f.eb_box_events.size()) +
         " L-EB boxes hold < " + std::to_string(params_.min_box_events) + " event pixels";
}

std::optional<std::string> QualityFilter::count_jump(std::span<const FrameQuality> frames,
                                                     std::size_t i) const {
  const std::size_t w = static_cast<std::size_t>(params_.count_window);
  std::vector<double> around;
  for (std::size_t j = i >= w ? i - w : 0; j <= std::min(frames.size() - 1, i + w); ++j) {
    if (j != i) around.push_back(double(frames[j].rgb_labels));
  }
  if (around.empty()) return std::nullopt;
  std::sort(around.begin(), around.end());
  const std::size_t m = around.size() / 2;
  const double median = around.size() % 2 ? around[m] : 0.5 * (around[m - 1] + around[m]);
  const double limit =
      std::max(double(params_.max_count_jump), params_.max_count_jump_ratio * median);
  const double n = double(frames[i].rgb_labels);
  if (std::abs(n - median) <= limit) return std::nullopt;
  char median_text[32];
  std::snprintf(median_text, sizeof median_text, "%g", median);
  return std::to_string(frames[i].rgb_labels) + " L-RGB labels, neighbours' median " + median_text;
}

std::vector<std::optional<std::string>> QualityFilter::process(
    std::span<const FrameQuality> frames) const {
  std::vector<std::optional<std::string>> out(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const FrameQuality& f = frames[i];
    if (!f.has_event_frame) {
      out[i] = "no event frame (stamp outside the event recording)";
    } else if (!f.motion_ready) {
      out[i] = "no motion mask yet (first frame of the motion pipeline)";
    } else if (auto e = empty_boxes(f)) {
      out[i] = e;
    } else {
      out[i] = count_jump(frames, i);
    }
  }
  return out;
}

}  // namespace evfuse::dataset
