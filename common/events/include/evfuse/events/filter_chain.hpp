#pragma once
/// @file
/// @brief FilterChain: the optional event filters applied in a fixed order (anti-flicker,
/// refractory, background activity, spatiotemporal, ROI); read from YAML by
/// filter_chain_from_yaml() (evfuse/events/config.hpp).

#include <optional>
#include <span>
#include <vector>

#include "evfuse/config/issues.hpp"
#include "evfuse/events/accumulator.hpp"
#include "evfuse/events/anti_flicker_filter.hpp"
#include "evfuse/events/background_activity_filter.hpp"
#include "evfuse/events/refractory_filter.hpp"
#include "evfuse/events/roi_filter.hpp"
#include "evfuse/events/spatiotemporal_filter.hpp"
#include "evfuse/events/time_guard.hpp"

namespace evfuse::events {

/// @brief Which filters run, with their parameters; a disengaged optional = filter off.
struct FilterChainParams {
  std::optional<AntiFlickerFilter::Params> anti_flicker;
  std::optional<RefractoryFilter::Params> refractory;
  std::optional<BackgroundActivityFilter::Params> background_activity;
  std::optional<SpatiotemporalFilter::Params> spatiotemporal;
  std::optional<RoiFilter::Params> roi;

  config::Issues validate() const;
};

/// @brief Runs the configured filters over spans of events; state persists across calls.
class FilterChain {
 public:
  explicit FilterChain(const FilterChainParams& params);
  /// @brief Appends the events surviving every enabled filter to `out`; returns how many.
  std::size_t process(std::span<const Event> in, std::vector<Event>& out);
  /// @brief True when no filter is enabled (process() copies).
  bool empty() const;
  /// @brief Forgets every filter's state (after a time discontinuity, e.g. a sensor restart).
  void reset();

 private:
  template <class F>
  void stage(std::optional<F>& filter, std::vector<Event>& data);

  std::optional<AntiFlickerFilter> anti_flicker_;
  std::optional<RefractoryFilter> refractory_;
  std::optional<BackgroundActivityFilter> background_activity_;
  std::optional<SpatiotemporalFilter> spatiotemporal_;
  std::optional<RoiFilter> roi_;
  std::vector<Event> a_, b_;
};

static_assert(EventFilter<FilterChain>);

}  // namespace evfuse::events
