#include "evfuse/events/filter_chain.hpp"

#include <optional>

namespace evfuse::events {

namespace {

template <class P>
void add(config::Issues& out, const std::optional<P>& p) {
  if (!p) return;
  const auto issues = p->validate();
  out.insert(out.end(), issues.begin(), issues.end());
}

}  // namespace

config::Issues FilterChainParams::validate() const {
  config::Issues issues;
  add(issues, anti_flicker);
  add(issues, refractory);
  add(issues, background_activity);
  add(issues, spatiotemporal);
  add(issues, roi);
  return issues;
}

FilterChain::FilterChain(const FilterChainParams& p) {
  if (p.anti_flicker) anti_flicker_.emplace(*p.anti_flicker);
  if (p.refractory) refractory_.emplace(*p.refractory);
  if (p.background_activity) background_activity_.emplace(*p.background_activity);
  if (p.spatiotemporal) spatiotemporal_.emplace(*p.spatiotemporal);
  if (p.roi) roi_.emplace(*p.roi);
}

bool FilterChain::empty() const {
  return !anti_flicker_ && !refractory_ && !background_activity_ && !spatiotemporal_ && !roi_;
}

template <class F>
void FilterChain::stage(std::optional<F>& filter, std::vector<Event>& data) {
  if (!filter) return;
  b_.clear();
  filter->process(data, b_);
  data.swap(b_);
}

std::size_t FilterChain::process(std::span<const Event> in, std::vector<Event>& out) {
  a_.assign(in.begin(), in.end());
  stage(anti_flicker_, a_);
  stage(refractory_, a_);
  stage(background_activity_, a_);
  stage(spatiotemporal_, a_);
  stage(roi_, a_);
  out.insert(out.end(), a_.begin(), a_.end());
  return a_.size();
}

void FilterChain::reset() {
  const auto clear = [](auto& f) {
    if (f) f->reset();
  };
  clear(anti_flicker_);
  clear(refractory_);
  clear(background_activity_);
  clear(spatiotemporal_);
  clear(roi_);
}

}  // namespace evfuse::events
