#include "evfuse/events/refractory_filter.hpp"

#include <algorithm>
#include <limits>

#include "evfuse/events/filter.hpp"
#include "params_util.hpp"

namespace evfuse::events {
namespace {
constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min() / 4;
}  // namespace

config::Issues RefractoryFilter::Params::validate() const {
  config::Issues issues;
  detail::require_sensor(issues, "refractory.sensor", sensor);
  config::require_positive(issues, "refractory.period_s", detail::to_seconds(period));
  return issues;
}

RefractoryFilter::RefractoryFilter(const Params& params) : params_(params) {
  detail::throw_if_invalid(params_.validate());
  last_kept_.assign(static_cast<std::size_t>(params_.sensor.width) * params_.sensor.height, kNever);
}

void RefractoryFilter::reset() { std::fill(last_kept_.begin(), last_kept_.end(), kNever); }

std::size_t RefractoryFilter::process(std::span<const Event> in, std::vector<Event>& out) {
  const std::size_t before = out.size();
  const SensorSize sensor = params_.sensor;
  const std::int64_t period = params_.period.count();
  std::int64_t* const last = last_kept_.data();
  for (const Event& e : in) {
    if (!on_sensor(e, sensor)) continue;
    const std::int64_t t = e.t.count();
    std::int64_t& l = last[static_cast<std::size_t>(e.y) * sensor.width + e.x];
    if (t - l >= period) {
      l = t;
      out.push_back(e);
    }
  }
  return out.size() - before;
}

}  // namespace evfuse::events
