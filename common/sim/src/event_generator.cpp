#include "evfuse/sim/event_generator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/core.hpp>

namespace evfuse::sim {

config::Issues EventGenerator::Params::validate() const {
  config::Issues issues;
  if (sensor.width < 1 || sensor.width > 2047 || sensor.height < 1 || sensor.height > 2047)
    issues.push_back({"event_size", "expected 1..2047 pixels per side (EVT 3.0 addresses)"});
  if (!(contrast_on > 0.01) || !(contrast_off > 0.01))
    issues.push_back({"contrast", "expected thresholds > 0.01 (log units)"});
  if (!(contrast_sigma >= 0) || contrast_sigma > std::min(contrast_on, contrast_off) / 3)
    issues.push_back({"contrast_sigma", "expected 0 <= sigma <= C / 3"});
  if (refractory.count() < 0) issues.push_back({"refractory", "expected >= 0 us"});
  if (!(background_rate_hz >= 0) || !(hot_pixel_rate_hz >= 0))
    issues.push_back({"noise_rate", "expected rates >= 0 Hz"});
  if (!(hot_pixel_fraction >= 0 && hot_pixel_fraction <= 0.01))
    issues.push_back({"hot_pixels", "expected a fraction in [0, 0.01]"});
  if (!(log_eps > 0)) issues.push_back({"log_eps", "expected > 0"});
  if (max_events_per_step < 1) issues.push_back({"max_events_per_step", "expected >= 1"});
  return issues;
}

EventGenerator::EventGenerator(const Params& params, std::uint64_t seed)
    : params_(params), rng_(seed) {
  if (!params_.validate().empty()) throw std::invalid_argument("EventGenerator: invalid params");
  const cv::Size size(params_.sensor.width, params_.sensor.height);
  c_on_.create(size, CV_32FC1);
  c_off_.create(size, CV_32FC1);
  std::normal_distribution<double> n(0, params_.contrast_sigma);
  const double floor_c = 0.01;
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      c_on_.at<float>(y, x) = static_cast<float>(std::max(floor_c, params_.contrast_on + n(rng_)));
      c_off_.at<float>(y, x) =
          static_cast<float>(std::max(floor_c, params_.contrast_off + n(rng_)));
    }
  }
  const auto pixels = static_cast<std::uint64_t>(size.area());
  const auto hot = static_cast<std::uint64_t>(
      std::llround(params_.hot_pixel_fraction * static_cast<double>(pixels)));
  std::uniform_int_distribution<std::uint64_t> pick(0, pixels - 1);
  for (std::uint64_t k = 0; k < hot; ++k) hot_.push_back(static_cast<std::uint32_t>(pick(rng_)));
  std::sort(hot_.begin(), hot_.end());
  hot_.erase(std::unique(hot_.begin(), hot_.end()), hot_.end());
}

void EventGenerator::to_log(const cv::Mat& intensity, cv::Mat& log_out) const {
  if (intensity.type() != CV_32FC1 || intensity.cols != params_.sensor.width ||
      intensity.rows != params_.sensor.height) {
    throw std::invalid_argument("EventGenerator: expected a sensor-sized CV_32FC1 image");
  }
  cv::max(intensity, 0.0, log_out);
  log_out += params_.log_eps;
  cv::log(log_out, log_out);
}

void EventGenerator::reset(const cv::Mat& intensity, Microseconds t) {
  to_log(intensity, prev_);
  ref_.create(prev_.size(), CV_32FC1);
  std::uniform_real_distribution<float> u(0, 1);
  for (int y = 0; y < prev_.rows; ++y) {
    for (int x = 0; x < prev_.cols; ++x) {
      ref_.at<float>(y, x) = prev_.at<float>(y, x) - u(rng_) * c_on_.at<float>(y, x);
    }
  }
  last_t_.assign(static_cast<std::size_t>(prev_.total()),
                 std::numeric_limits<std::int64_t>::min() / 2);
  t_prev_ = t;
  started_ = true;
}

void EventGenerator::process(const cv::Mat& intensity, Microseconds t, std::vector<Event>& out) {
  if (!started_) throw std::logic_error("EventGenerator: process() before reset()");
  if (t <= t_prev_) throw std::invalid_argument("EventGenerator: time must increase");
  to_log(intensity, now_);
  const std::size_t first = out.size();
  const auto t0 = t_prev_.count();
  const double dt = static_cast<double>(t.count() - t0);
  const auto refractory = params_.refractory.count();
  const int max_events = params_.max_events_per_step;
  for (int y = 0; y < now_.rows; ++y) {
    const float* l1 = now_.ptr<float>(y);
    const float* l0 = prev_.ptr<float>(y);
    const float* con = c_on_.ptr<float>(y);
    const float* coff = c_off_.ptr<float>(y);
    float* ref = ref_.ptr<float>(y);
    std::int64_t* last = last_t_.data() + static_cast<std::size_t>(y) * now_.cols;
    for (int x = 0; x < now_.cols; ++x) {
      const float d = l1[x] - ref[x];
      const bool on = d >= con[x];
      if (!on && d > -coff[x]) continue;
      const float c = on ? con[x] : -coff[x];
      const double slope = static_cast<double>(l1[x]) - l0[x];
      for (int k = 0; k < max_events && (on ? l1[x] - ref[x] >= c : l1[x] - ref[x] <= c); ++k) {
        ref[x] += c;
        double frac = slope != 0 ? (ref[x] - l0[x]) / slope : 1.0;
        frac = std::clamp(frac, 0.0, 1.0 - 1e-9);
        const auto te = t0 + static_cast<std::int64_t>(frac * dt);
        if (te - last[x] < refractory) continue;
        last[x] = te;
        out.push_back({Microseconds{te}, static_cast<std::uint16_t>(x),
                       static_cast<std::uint16_t>(y), on ? Polarity::kOn : Polarity::kOff});
      }
    }
  }
  add_noise(t_prev_, t, out);
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
            [](const Event& a, const Event& b) {
              if (a.t != b.t) return a.t < b.t;
              if (a.y != b.y) return a.y < b.y;
              if (a.x != b.x) return a.x < b.x;
              return a.p < b.p;
            });
  std::swap(prev_, now_);
  t_prev_ = t;
}

void EventGenerator::add_noise(Microseconds t0, Microseconds t1, std::vector<Event>& out) {
  const double seconds = static_cast<double>((t1 - t0).count()) * 1e-6;
  const auto w = params_.sensor.width;
  const auto pixels = static_cast<std::uint64_t>(w) * params_.sensor.height;
  std::uniform_int_distribution<std::int64_t> when(t0.count(), t1.count() - 1);
  std::uniform_int_distribution<std::uint64_t> where(0, pixels - 1);
  std::bernoulli_distribution polarity(0.5);
  auto emit = [&](std::uint64_t pixel) {
    out.push_back({Microseconds{when(rng_)}, static_cast<std::uint16_t>(pixel % w),
                   static_cast<std::uint16_t>(pixel / w),
                   polarity(rng_) ? Polarity::kOn : Polarity::kOff});
  };
  const double mean = params_.background_rate_hz * static_cast<double>(pixels) * seconds;
  if (mean > 0) {
    const int n = std::poisson_distribution<int>(mean)(rng_);
    for (int k = 0; k < n; ++k) emit(where(rng_));
  }
  const double hot_mean = params_.hot_pixel_rate_hz * seconds;
  if (hot_mean > 0) {
    std::poisson_distribution<int> hot(hot_mean);
    for (std::uint32_t pixel : hot_) {
      const int n = hot(rng_);
      for (int k = 0; k < n; ++k) emit(pixel);
    }
  }
}

}  // namespace evfuse::sim
