#include "evfuse/events/anti_flicker_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "evfuse/events/filter.hpp"
#include "params_util.hpp"

namespace evfuse::events {
namespace {
constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min() / 4;

// Frequency band [lo, hi] Hz -> period band in whole microseconds, rounded outwards.
std::pair<std::int64_t, std::int64_t> period_band(double lo_hz, double hi_hz) {
  return {static_cast<std::int64_t>(std::floor(1e6 / hi_hz)),
          static_cast<std::int64_t>(std::ceil(1e6 / lo_hz))};
}
}  // namespace

config::Issues AntiFlickerFilter::Params::validate() const {
  config::Issues issues;
  detail::require_sensor(issues, "anti_flicker.sensor", sensor);
  config::require_range(issues, "anti_flicker.tolerance", tolerance, 0.0, 0.5);
  double shortest_period_us = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < mains_hz.size(); ++i) {
    const std::string key = "anti_flicker.mains_hz[" + std::to_string(i) + "]";
    config::require_range(issues, key, mains_hz[i], 1.0, 10'000.0);
    if (mains_hz[i] > 0) {
      shortest_period_us = std::min(shortest_period_us, 1e6 / (mains_hz[i] * (1.0 + tolerance)));
    }
  }
  const bool band = band_max_hz > 0.0 || band_min_hz > 0.0;
  if (band) {
    config::require_range(issues, "anti_flicker.band_min_hz", band_min_hz, 1.0, 10'000.0);
    config::require_range(issues, "anti_flicker.band_max_hz", band_max_hz, 1.0, 10'000.0);
    if (band_max_hz < band_min_hz) {
      issues.push_back({"anti_flicker.band_max_hz", "expected band_max_hz >= band_min_hz"});
    }
    if (band_max_hz > 0) shortest_period_us = std::min(shortest_period_us, 1e6 / band_max_hz);
  }
  if (mains_hz.empty() && !band) {
    issues.push_back({"anti_flicker.mains_hz", "expected at least one frequency or a band"});
  }
  config::require_range(issues, "anti_flicker.block_size", block_size, 1, 64);
  config::require_range(issues, "anti_flicker.confirm_periods", confirm_periods, 1, 255);
  config::require_range(issues, "anti_flicker.max_confidence", max_confidence, 1, 255);
  if (max_confidence < confirm_periods) {
    issues.push_back({"anti_flicker.max_confidence", "expected max_confidence >= confirm_periods"});
  }
  const double merge_us = static_cast<double>(merge_window.count());
  if (merge_us < 0) issues.push_back({"anti_flicker.merge_window_s", "expected a value >= 0"});
  if (merge_us >= shortest_period_us) {
    issues.push_back({"anti_flicker.merge_window_s",
                      "expected a merge window shorter than the shortest flicker period"});
  }
  return issues;
}

AntiFlickerFilter::AntiFlickerFilter(const Params& params) : params_(params) {
  detail::throw_if_invalid(params_.validate());
  for (double f : params_.mains_hz) {
    auto [lo, hi] = period_band(f * (1.0 - params_.tolerance), f * (1.0 + params_.tolerance));
    bands_.push_back({lo, hi});
  }
  if (params_.band_max_hz > 0.0) {
    auto [lo, hi] = period_band(params_.band_min_hz, params_.band_max_hz);
    bands_.push_back({lo, hi});
  }
  std::int64_t longest = 0;
  for (const Band& b : bands_) longest = std::max(longest, b.max_period);
  timeout_ = 2 * longest;
  const auto bs = static_cast<std::size_t>(params_.block_size);
  cells_x_ = (params_.sensor.width + bs - 1) / bs;
  const std::size_t cells_y = (params_.sensor.height + bs - 1) / bs;
  cells_.assign(cells_x_ * cells_y, Cell{kNever, 0, 0});
}

void AntiFlickerFilter::reset() { std::fill(cells_.begin(), cells_.end(), Cell{kNever, 0, 0}); }

std::size_t AntiFlickerFilter::cell_index(std::uint16_t x, std::uint16_t y) const noexcept {
  const auto bs = static_cast<std::size_t>(params_.block_size);
  return (y / bs) * cells_x_ + x / bs;
}

bool AntiFlickerFilter::is_flickering(std::uint16_t x, std::uint16_t y) const noexcept {
  if (x >= params_.sensor.width || y >= params_.sensor.height) return false;
  return cells_[cell_index(x, y)].confidence >= params_.confirm_periods;
}

std::size_t AntiFlickerFilter::process(std::span<const Event> in, std::vector<Event>& out) {
  const std::size_t before = out.size();
  const SensorSize sensor = params_.sensor;
  const std::int64_t merge = params_.merge_window.count();
  const std::int64_t timeout = timeout_;
  const auto confirm = static_cast<std::uint8_t>(params_.confirm_periods);
  const auto max_conf = static_cast<std::uint8_t>(params_.max_confidence);
  const Band* const bands = bands_.data();
  const std::size_t n_bands = bands_.size();
  const bool per_pixel = params_.block_size == 1;

  for (const Event& e : in) {
    if (!on_sensor(e, sensor)) continue;
    const std::int64_t t = e.t.count();
    Cell& c = cells_[per_pixel ? static_cast<std::size_t>(e.y) * sensor.width + e.x
                               : cell_index(e.x, e.y)];
    if (t - c.last_rise > timeout) {  // no rise for too long: whatever blinked has stopped
      c.last_rise = kNever;
      c.confidence = 0;
    }
    const bool on = e.p == Polarity::kOn;
    if (on && c.last_on == 0) {  // a rise
      if (c.last_rise == kNever) {
        c.last_rise = t;
      } else {
        const std::int64_t d = t - c.last_rise;
        if (d >= merge) {
          bool in_band = false;
          for (std::size_t b = 0; b < n_bands; ++b) {
            in_band |= d >= bands[b].min_period && d <= bands[b].max_period;
          }
          if (in_band) {
            if (c.confidence < max_conf) ++c.confidence;
          } else if (c.confidence > 0) {
            --c.confidence;
          }
          c.last_rise = t;
        }
      }
    }
    c.last_on = on ? 1 : 0;
    if (c.confidence < confirm) out.push_back(e);
  }
  return out.size() - before;
}

}  // namespace evfuse::events
