#include "evfuse/events/background_activity_filter.hpp"

#include <algorithm>
#include <limits>

#include "evfuse/events/filter.hpp"
#include "params_util.hpp"

namespace evfuse::events {
namespace {
// Far enough in the past that t - kNever never overflows and always exceeds max_dt.
constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min() / 4;
}  // namespace

config::Issues BackgroundActivityFilter::Params::validate() const {
  config::Issues issues;
  detail::require_sensor(issues, "background_activity.sensor", sensor);
  config::require_positive(issues, "background_activity.max_dt_s", detail::to_seconds(max_dt));
  return issues;
}

BackgroundActivityFilter::BackgroundActivityFilter(const Params& params) : params_(params) {
  detail::throw_if_invalid(params_.validate());
  stride_ = static_cast<std::size_t>(params_.sensor.width) + 2;
  support_.assign(stride_ * (static_cast<std::size_t>(params_.sensor.height) + 2), kNever);
}

void BackgroundActivityFilter::reset() { std::fill(support_.begin(), support_.end(), kNever); }

std::size_t BackgroundActivityFilter::process(std::span<const Event> in, std::vector<Event>& out) {
  const std::size_t before = out.size();
  const SensorSize sensor = params_.sensor;
  const std::int64_t max_dt = params_.max_dt.count();
  const std::size_t stride = stride_;
  std::int64_t* const s = support_.data();
  for (const Event& e : in) {
    if (!on_sensor(e, sensor)) continue;
    const std::int64_t t = e.t.count();
    const std::size_t c = (e.y + 1U) * stride + (e.x + 1U);
    if (t - s[c] <= max_dt) out.push_back(e);
    // Times are non-decreasing, so writing t keeps the per-cell maximum.
    std::int64_t* up = s + (c - stride);
    std::int64_t* down = s + (c + stride);
    up[-1] = up[0] = up[1] = t;
    s[c - 1] = s[c + 1] = t;
    down[-1] = down[0] = down[1] = t;
  }
  return out.size() - before;
}

}  // namespace evfuse::events
