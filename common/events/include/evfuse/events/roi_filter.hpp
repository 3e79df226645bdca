#pragma once
/// @file
/// @brief Region-of-interest filter: keep (or drop) the events inside a set of rectangles.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "evfuse/config/issues.hpp"
#include "evfuse/core/event.hpp"
#include "evfuse/events/filter.hpp"

namespace evfuse::events {

/// @brief An axis-aligned pixel rectangle: x in [x, x + width), y in [y, y + height).
struct PixelRect {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;

  /// @brief True when (px, py) lies inside.
  constexpr bool contains(int px, int py) const noexcept {
    return px >= x && px < x + width && py >= y && py < y + height;
  }
  friend bool operator==(const PixelRect&, const PixelRect&) = default;
};

/// @brief Keeps (kKeepInside) or drops (kDropInside) the events inside the union of rectangles.
///
/// Rectangles may overlap and may extend past the sensor (they are clipped). Stateless apart
/// from a per-pixel lookup table built once, so splitting the stream cannot change the output.
class RoiFilter {
 public:
  /// @brief What happens to events inside the union of the rectangles.
  enum class Mode : std::uint8_t { kKeepInside, kDropInside };

  /// @brief Configuration; keys are reported under "roi.".
  struct Params {
    SensorSize sensor{640, 480};
    Mode mode = Mode::kKeepInside;
    std::vector<PixelRect> rects;

    /// @brief Range checks: sensor non-empty, each rectangle non-empty (rects[i].width/height
    /// > 0).
    config::Issues validate() const;
  };

  /// @brief Builds the filter; `params` must validate.
  explicit RoiFilter(const Params& params);

  /// @brief Appends the kept events of `in` to `out`; returns how many were appended.
  std::size_t process(std::span<const Event> in, std::vector<Event>& out);
  /// @brief No state to forget; present for the EventFilter concept.
  void reset() {}
  /// @brief True when an event at (x, y) would be kept.
  bool keeps(std::uint16_t x, std::uint16_t y) const noexcept;
  /// @brief The configuration in use.
  const Params& params() const noexcept { return params_; }

 private:
  Params params_;
  std::vector<std::uint8_t> keep_;  // per-pixel 1 = keep
};

static_assert(EventFilter<RoiFilter>);

}  // namespace evfuse::events
