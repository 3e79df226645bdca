#pragma once
/// @file
/// @brief Anti-flicker filter: removes pixels that blink at mains-driven street-light
/// frequencies (100 Hz from 50 Hz mains, 120 Hz from 60 Hz mains, or a configured band).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "evfuse/config/issues.hpp"
#include "evfuse/core/event.hpp"
#include "evfuse/core/time.hpp"
#include "evfuse/events/filter.hpp"

namespace evfuse::events {

/// @brief Per-cell period estimation on polarity transitions, with a confidence count.
///
/// The sensor is divided into cells of block_size x block_size pixels (1 = per pixel). A
/// flickering light makes each of its cells emit one ON burst per period, so the algorithm
/// watches *rises*: an ON event whose cell's previous event was OFF (or that is the cell's first
/// event since its state was cleared). For each rise at time t:
/// - no previous rise: it is recorded;
/// - t - last_rise < merge_window: ignored (jitter inside the same ON burst);
/// - t - last_rise inside one of the period bands: confidence + 1 (saturating at
///   max_confidence) and the rise is recorded;
/// - otherwise: confidence - 1 (not below 0) and the rise is recorded.
/// The period bands are 1/f for f in [f (1 - tolerance), f (1 + tolerance)] for each
/// f in mains_hz, plus [1/band_max_hz, 1/band_min_hz] when band_max_hz > 0.
/// When no rise happened for 2x the longest band period, the cell's confidence is cleared.
///
/// An event is removed iff, after its own update, its cell's confidence >= confirm_periods.
/// So a steady flicker is removed from its (confirm_periods + 1)-th rise on (the first
/// confirm_periods cycles pass), and a moving edge, which passes a pixel once and makes at most
/// one rise there, never reaches confirm_periods >= 2. Every on-sensor event updates the state,
/// whether it is removed or not.
class AntiFlickerFilter {
 public:
  /// @brief Configuration; keys are reported under "anti_flicker.".
  struct Params {
    SensorSize sensor{640, 480};
    std::vector<double> mains_hz{100.0, 120.0};  ///< Flicker frequencies (twice the mains).
    double tolerance = 0.1;    ///< Relative half-width of the band around each mains_hz.
    double band_min_hz = 0.0;  ///< Extra band [band_min_hz, band_max_hz]; off when max is 0.
    double band_max_hz = 0.0;
    int block_size = 1;                ///< Cell edge in pixels.
    int confirm_periods = 2;           ///< Confidence at which a cell counts as flickering.
    int max_confidence = 6;            ///< Saturation (hysteresis against occasional noise).
    Microseconds merge_window{1'500};  ///< Rises closer than this to the last one are merged.

    /// @brief Range checks; also requires at least one band, every band period longer than
    /// merge_window, and confirm_periods <= max_confidence.
    config::Issues validate() const;
  };

  /// @brief Builds the filter; `params` must validate.
  explicit AntiFlickerFilter(const Params& params);

  /// @brief Appends the non-flicker events of `in` to `out`; returns how many were appended.
  std::size_t process(std::span<const Event> in, std::vector<Event>& out);
  /// @brief Forgets all history.
  void reset();
  /// @brief True when the cell holding pixel (x, y) is currently classified as flickering.
  bool is_flickering(std::uint16_t x, std::uint16_t y) const noexcept;
  /// @brief The configuration in use.
  const Params& params() const noexcept { return params_; }

 private:
  struct Band {
    std::int64_t min_period;
    std::int64_t max_period;
  };
  struct Cell {
    std::int64_t last_rise;
    std::uint8_t confidence;
    std::uint8_t last_on;  // 1 when the cell's previous event was ON
  };
  std::size_t cell_index(std::uint16_t x, std::uint16_t y) const noexcept;

  Params params_;
  std::vector<Band> bands_;
  std::int64_t timeout_ = 0;
  std::size_t cells_x_ = 0;
  std::vector<Cell> cells_;
};

static_assert(EventFilter<AntiFlickerFilter>);

}  // namespace evfuse::events
