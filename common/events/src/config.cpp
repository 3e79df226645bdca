#include "evfuse/events/config.hpp"

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace evfuse::events {

namespace {

Microseconds us(const config::Node& n, std::string_view key) {
  return std::chrono::duration_cast<Microseconds>(n.get_seconds(key));
}

// Every filter's settings are read (and type-checked) even when it is disabled, so a config
// keeps all its keys valid; only enabled filters are kept.
template <class P, class Read>
std::optional<P> read_filter(const config::Node& filters, std::string_view name, Read read) {
  const auto n = filters.section(name);
  const bool enabled = n.get<bool>("enabled");
  P params = read(n);
  return enabled ? std::optional<P>(std::move(params)) : std::nullopt;
}

RoiFilter::Params roi_from_yaml(const config::Node& n, SensorSize sensor) {
  RoiFilter::Params r;
  r.sensor = sensor;
  const auto mode = n.get<std::string>("mode");
  if (mode != "keep_inside" && mode != "drop_inside") {
    n.fail("mode", "expected one of {keep_inside, drop_inside}, got '" + mode + "'");
  }
  r.mode = mode == "keep_inside" ? RoiFilter::Mode::kKeepInside : RoiFilter::Mode::kDropInside;
  const auto v = n.get_list<int>("rects");
  if (v.size() % 4 != 0) n.fail("rects", "expected x, y, width, height per rectangle");
  for (std::size_t i = 0; i < v.size(); i += 4) {
    r.rects.push_back({v[i], v[i + 1], v[i + 2], v[i + 3]});
  }
  return r;
}

}  // namespace

Accumulator::Params accumulator_from_yaml(const config::Node& n, SensorSize sensor) {
  Accumulator::Params a;
  a.sensor = sensor;
  const auto kind = n.get<std::string>("kind");
  if (kind == "polarity") {
    a.kind = FrameKind::kPolarity;
  } else if (kind == "binary") {
    a.kind = FrameKind::kBinary;
  } else if (kind == "time_surface") {
    a.kind = FrameKind::kTimeSurface;
  } else {
    n.fail("kind", "expected one of {polarity, binary, time_surface}, got '" + kind + "'");
  }
  a.window = us(n, "window_s");
  const double rate = n.get<double>("frame_rate_hz");
  if (rate < 0) n.fail("frame_rate_hz", "expected a value >= 0 (0 = at RGB frame stamps only)");
  a.period =
      rate > 0 ? std::chrono::duration_cast<Microseconds>(std::chrono::duration<double>(1.0 / rate))
               : Microseconds(0);
  a.skip_empty = n.get<bool>("skip_empty");
  a.tau = us(n, "tau_s");
  a.signed_polarity = n.get<bool>("signed_polarity");
  return a;
}

TimeGuard::Params time_guard_from_yaml(const config::Node& n) {
  return {us(n, "clamp_back_s"), us(n, "max_jump_s"), us(n, "confirm_s")};
}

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

FilterChainParams filter_chain_from_yaml(const config::Node& f, SensorSize sensor) {
  FilterChainParams p;
  p.anti_flicker = read_filter<AntiFlickerFilter::Params>(
      f, "anti_flicker", [&](const config::Node& n) { return anti_flicker_from_yaml(n, sensor); });
  p.refractory = read_filter<RefractoryFilter::Params>(f, "refractory", [&](const config::Node& n) {
    return RefractoryFilter::Params{sensor, us(n, "period_s")};
  });
  p.background_activity = read_filter<BackgroundActivityFilter::Params>(
      f, "background_activity", [&](const config::Node& n) {
        return BackgroundActivityFilter::Params{sensor, us(n, "max_dt_s")};
      });
  p.spatiotemporal =
      read_filter<SpatiotemporalFilter::Params>(f, "spatiotemporal", [&](const config::Node& n) {
        return SpatiotemporalFilter::Params{sensor, n.get<int>("radius_x"), n.get<int>("radius_y"),
                                            us(n, "window_s"), n.get<int>("min_events")};
      });
  p.roi = read_filter<RoiFilter::Params>(
      f, "roi", [&](const config::Node& n) { return roi_from_yaml(n, sensor); });
  return p;
}

}  // namespace evfuse::events
