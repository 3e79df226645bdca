#include "evfuse/events/filter_chain.hpp"

#include <chrono>

namespace evfuse::events {

namespace {

Microseconds us(const config::Node& n, std::string_view key) {
  return std::chrono::duration_cast<Microseconds>(n.get_seconds(key));
}

template <class P>
void add(config::Issues& out, const std::optional<P>& p) {
  if (!p) return;
  const auto issues = p->validate();
  out.insert(out.end(), issues.begin(), issues.end());
}

}  // namespace

AntiFlickerFilter::Params anti_flicker_from_yaml(const config::Node& n, SensorSize sensor) {
  AntiFlickerFilter::Params p;
  p.sensor = sensor;
  p.mains_hz = n.get_list<double>("mains_hz");
  p.tolerance = n.get<double>("tolerance");
  p.band_min_hz = n.get<double>("band_min_hz");
  p.band_max_hz = n.get<double>("band_max_hz");
  p.block_size = n.get<int>("block_size");
  p.confirm_periods = n.get<int>("confirm_periods");
  p.max_confidence = n.get<int>("max_confidence");
  p.merge_window = us(n, "merge_window_s");
  return p;
}

FilterChainParams FilterChainParams::from_yaml(const config::Node& f, SensorSize sensor) {
  FilterChainParams p;
  if (const auto n = f.section("anti_flicker"); n.get<bool>("enabled")) {
    p.anti_flicker = anti_flicker_from_yaml(n, sensor);
  }
  if (const auto n = f.section("refractory"); n.get<bool>("enabled")) {
    p.refractory = RefractoryFilter::Params{sensor, us(n, "period_s")};
  }
  if (const auto n = f.section("background_activity"); n.get<bool>("enabled")) {
    p.background_activity = BackgroundActivityFilter::Params{sensor, us(n, "max_dt_s")};
  }
  if (const auto n = f.section("spatiotemporal"); n.get<bool>("enabled")) {
    p.spatiotemporal =
        SpatiotemporalFilter::Params{sensor, n.get<int>("radius_x"), n.get<int>("radius_y"),
                                     us(n, "window_s"), n.get<int>("min_events")};
  }
  if (const auto n = f.section("roi"); n.get<bool>("enabled")) {
    RoiFilter::Params r;
    r.sensor = sensor;
    const auto mode = n.get<std::string>("mode");
    if (mode != "keep_inside" && mode != "drop_inside") {
      n.fail("mode", "expected one of {keep_inside, drop_inside}, got '" + mode + "'");
    }
    r.mode = mode == "keep_inside" ? RoiFilter::Mode::kKeepInside : RoiFilter::Mode::kDropInside;
    const auto v = n.get_list<int>("rects");
    if (v.size() % 4 != 0) n.fail("rects", "expected x, y, width, height per rectangle");
    for (std::size_t i = 0; i < v.size(); i += 4)
      r.rects.push_back({v[i], v[i + 1], v[i + 2], v[i + 3]});
    p.roi = r;
  }
  return p;
}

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

}  // namespace evfuse::events
