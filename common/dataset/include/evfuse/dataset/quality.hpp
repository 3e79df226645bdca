#pragma once
/// @file
/// @brief The dataset's quality filter: frames whose pseudo-labels are obviously wrong are
/// excluded, each with its reason (the paper filtered such frames by hand).

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "evfuse/config/issues.hpp"

namespace evfuse::dataset {

/// @brief What the filter knows of one frame.
struct FrameQuality {
  bool motion_ready = true;        ///< The motion pipeline had a mask (false for its first frame).
  bool has_event_frame = true;     ///< The stamp got an event frame.
  std::size_t rgb_labels = 0;      ///< L-RGB count.
  std::vector<int> eb_box_events;  ///< Active event pixels inside each L-EB box.
};

/// @brief Settings (keys under `quality.`).
struct QualityParams {
  int min_box_events = 5;        ///< An L-EB box with fewer active event pixels is empty.
  double max_empty_share = 0.5;  ///< Excluded: more than this share of the L-EB boxes empty.
  int count_window = 2;          ///< Frames each side whose L-RGB counts give the median.
  int max_count_jump = 3;        ///< Excluded: |count - median| > max(this, ratio * median).
  double max_count_jump_ratio = 0.5;
  /// @brief Ranges (non-negative counts, shares in [0, 1]).
  config::Issues validate() const;
};

/// @brief Decides which frames stay.
class QualityFilter {
 public:
  explicit QualityFilter(const QualityParams& params) : params_(params) {}

  /// @brief One entry per frame, in order: nullopt = kept, else the reason it is excluded, e.g.
  /// "2 of 3 L-EB boxes hold < 5 event pixels" or "12 L-RGB labels, neighbours' median 5".
  /// Checked in this order: no event frame, no motion mask yet, empty L-EB boxes, count jump
  /// (the median over the window's other frames, excluded ones included).
  std::vector<std::optional<std::string>> process(std::span<const FrameQuality> frames) const;

  const QualityParams& params() const { return params_; }

 private:
  QualityParams params_;
  std::optional<std::string> empty_boxes(const FrameQuality& f) const;
  std::optional<std::string> count_jump(std::span<const FrameQuality> frames, std::size_t i) const;
};

}  // namespace evfuse::dataset
