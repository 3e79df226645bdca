#include "evfuse/events/accumulator.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

#include <opencv2/imgproc.hpp>

#include "evfuse/events/filter.hpp"
#include "params_util.hpp"

namespace evfuse::events {
namespace {

bool before_time(const Event& e, Microseconds t) { return e.t < t; }

// Floor division for possibly negative numerators (period > 0).
std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  if ((a % b != 0) && (a < 0)) --q;
  return q;
}

}  // namespace

std::span<const Event> events_in_window(std::span<const Event> sorted, Microseconds window_end,
                                        Microseconds window) {
  const auto lo = std::lower_bound(sorted.begin(), sorted.end(), window_end - window, before_time);
  const auto hi = std::lower_bound(lo, sorted.end(), window_end, before_time);
  return {lo, hi};
}

void render_polarity(std::span<const Event> events, SensorSize sensor, cv::Mat& image) {
  image.create(sensor.height, sensor.width, CV_8UC1);
  image.setTo(cv::Scalar(kPixelNone));
  for (const Event& e : events) {
    if (!on_sensor(e, sensor)) continue;
    image.ptr<std::uint8_t>(e.y)[e.x] = e.p == Polarity::kOn ? kPixelOn : kPixelOff;
  }
}

void render_binary(std::span<const Event> events, SensorSize sensor, cv::Mat& image) {
  cv::Mat raw = cv::Mat::zeros(sensor.height, sensor.width, CV_8UC1);
  for (const Event& e : events) {
    if (!on_sensor(e, sensor)) continue;
    raw.ptr<std::uint8_t>(e.y)[e.x] = 255;
  }
  cv::Mat dilated;
  cv::dilate(raw, dilated, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  image.release();  // medianBlur must not run in place on a shared buffer
  cv::medianBlur(dilated, image, 3);
}

void render_time_surface(std::span<const Event> events, SensorSize sensor, Microseconds t,
                         Microseconds tau, bool signed_polarity, cv::Mat& image) {
  image.create(sensor.height, sensor.width, CV_32FC1);
  image.setTo(cv::Scalar(0.0));
  const double inv_tau = 1.0 / static_cast<double>(tau.count());
  for (const Event& e : events) {
    if (!on_sensor(e, sensor)) continue;
    const double age = static_cast<double>((t - e.t).count());
    float v = static_cast<float>(std::exp(-age * inv_tau));
    if (signed_polarity && e.p == Polarity::kOff) v = -v;
    image.ptr<float>(e.y)[e.x] = v;
  }
}

config::Issues Accumulator::Params::validate() const {
  config::Issues issues;
  detail::require_sensor(issues, "accumulator.sensor", sensor);
  config::require_positive(issues, "accumulator.window_s", detail::to_seconds(window));
  if (period.count() < 0) issues.push_back({"accumulator.period_s", "expected a value >= 0"});
  config::require_positive(issues, "accumulator.tau_s", detail::to_seconds(tau));
  if (retention.count() < 0) {
    issues.push_back({"accumulator.retention_s", "expected a value >= 0"});
  }
  return issues;
}

Accumulator::Accumulator(const Params& params) : params_(params) {
  detail::throw_if_invalid(params_.validate());
}

void Accumulator::prefault(std::size_t events) {
  if (buffer_.size() >= events) return;
  const std::size_t live = buffer_.size();
  buffer_.resize(events);  // value-initialises, so every page is written once
  buffer_.resize(live);
}

void Accumulator::reset() {
  buffer_.clear();
  head_ = 0;
  requests_.clear();
  started_ = false;
  next_tick_ = Microseconds{0};
  horizon_ = Microseconds{0};
  have_horizon_ = false;
  discarded_any_ = false;
  last_discarded_ = Microseconds{0};
}

std::span<const Event> Accumulator::buffered() const noexcept {
  return std::span<const Event>(buffer_).subspan(head_);
}

Microseconds Accumulator::first_tick_after(Microseconds t) const {
  const std::int64_t period = params_.period.count();
  const std::int64_t k = floor_div((t - params_.phase).count(), period) + 1;
  return params_.phase + Microseconds{k * period};
}

void Accumulator::request(Microseconds t) {
  requests_.insert(std::upper_bound(requests_.begin(), requests_.end(), t), t);
}

void Accumulator::request(std::span<const Microseconds> times) {
  for (Microseconds t : times) request(t);
}

Frame Accumulator::render(Microseconds t) const {
  Frame f;
  f.t = t;
  const std::span<const Event> win = events_in_window(buffered(), t, params_.window);
  f.event_count = win.size();
  f.complete = !(discarded_any_ && last_discarded_ >= t - params_.window);
  switch (params_.kind) {
    case FrameKind::kPolarity:
      render_polarity(win, params_.sensor, f.image);
      break;
    case FrameKind::kBinary:
      render_binary(win, params_.sensor, f.image);
      break;
    case FrameKind::kTimeSurface:
      render_time_surface(win, params_.sensor, t, params_.tau, params_.signed_polarity, f.image);
      break;
  }
  return f;
}

std::size_t Accumulator::push(std::span<const Event> events, std::vector<Frame>& out) {
  if (events.empty()) return 0;
  if (!started_ && params_.period.count() > 0) {
    next_tick_ = first_tick_after(events.front().t);
    started_ = true;
  }
  const SensorSize sensor = params_.sensor;
  const bool all_on_sensor = std::all_of(events.begin(), events.end(),
                                         [sensor](const Event& e) { return on_sensor(e, sensor); });
  if (all_on_sensor) {
    buffer_.insert(buffer_.end(), events.begin(), events.end());
  } else {
    std::copy_if(events.begin(), events.end(), std::back_inserter(buffer_),
                 [sensor](const Event& e) { return on_sensor(e, sensor); });
  }
  if (!have_horizon_ || events.back().t > horizon_) horizon_ = events.back().t;
  have_horizon_ = true;
  const std::size_t n = emit_ready(out);
  trim();
  return n;
}

std::size_t Accumulator::flush(Microseconds now, std::vector<Frame>& out) {
  if (!have_horizon_ || now > horizon_) horizon_ = now;
  have_horizon_ = true;
  const std::size_t n = emit_ready(out);
  trim();
  return n;
}

std::size_t Accumulator::emit_ready(std::vector<Frame>& out) {
  if (!have_horizon_) return 0;
  std::size_t n = 0;
  const bool ticking = started_ && params_.period.count() > 0;
  for (;;) {
    const bool tick_ready = ticking && next_tick_ <= horizon_;
    const bool request_ready = !requests_.empty() && requests_.front() <= horizon_;
    if (!tick_ready && !request_ready) break;
    if (request_ready && (!tick_ready || requests_.front() <= next_tick_)) {
      out.push_back(render(requests_.front()));
      requests_.erase(requests_.begin());
      ++n;
      continue;
    }
    if (params_.skip_empty) {
      const std::span<const Event> live = buffered();
      if (events_in_window(live, next_tick_, params_.window).empty()) {
        // Jump straight to the first tick whose window can hold the next buffered event (or,
        // with none buffered, past the horizon: every tick up to it is empty).
        const auto next = std::lower_bound(live.begin(), live.end(), next_tick_, before_time);
        next_tick_ = first_tick_after(next != live.end() ? next->t : horizon_);
        continue;
      }
    }
    out.push_back(render(next_tick_));
    next_tick_ += params_.period;
    ++n;
  }
  return n;
}

void Accumulator::trim() {
  if (!have_horizon_) return;
  Microseconds keep_from = horizon_ - params_.retention - params_.window;
  if (started_ && params_.period.count() > 0) {
    keep_from = std::min(keep_from, next_tick_ - params_.window);
  }
  if (!requests_.empty()) keep_from = std::min(keep_from, requests_.front() - params_.window);
  const std::span<const Event> live = buffered();
  const auto cut = std::lower_bound(live.begin(), live.end(), keep_from, before_time);
  if (cut != live.begin()) {
    last_discarded_ = (cut - 1)->t;
    discarded_any_ = true;
    head_ += static_cast<std::size_t>(cut - live.begin());
  }
  if (head_ > 4096 && head_ * 2 > buffer_.size()) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(head_));
    head_ = 0;
  }
}

}  // namespace evfuse::events
