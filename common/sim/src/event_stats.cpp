#include "evfuse/sim/event_stats.hpp"

#include <cmath>

#include <opencv2/core.hpp>

namespace evfuse::sim {

double band_power_fraction(std::span<const double> signal, double sample_hz, double f_lo,
                           double f_hi, double f_min, double f_max, double* peak_hz) {
  if (peak_hz != nullptr) *peak_hz = 0;
  if (signal.size() < 4) return 0;
  double mean = 0;
  for (double v : signal) mean += v;
  mean /= static_cast<double>(signal.size());
  cv::Mat x(1, static_cast<int>(signal.size()), CV_64F);
  for (int i = 0; i < x.cols; ++i) x.at<double>(0, i) = signal[static_cast<std::size_t>(i)] - mean;
  cv::Mat spectrum;
  cv::dft(x, spectrum, cv::DFT_COMPLEX_OUTPUT);
  const double df = sample_hz / x.cols;
  double band = 0, total = 0, best = 0;
  for (int k = 1; k <= x.cols / 2; ++k) {
    const double f = k * df;
    if (f < f_min || f > f_max) continue;
    const auto c = spectrum.at<cv::Vec2d>(0, k);
    const double p = c[0] * c[0] + c[1] * c[1];
    total += p;
    if (f >= f_lo && f <= f_hi) band += p;
    if (p > best) {
      best = p;
      if (peak_hz != nullptr) *peak_hz = f;
    }
  }
  return total > 0 ? band / total : 0;
}

EventStatsAccumulator::EventStatsAccumulator(Microseconds begin, Microseconds end)
    : begin_(begin),
      bins_(static_cast<std::size_t>(std::max<std::int64_t>(0, (end - begin).count() / 1000)), 0) {}

void EventStatsAccumulator::add(std::span<const Event> events) {
  for (const Event& e : events) {
    (e.p == Polarity::kOn ? on_ : off_)++;
    const auto bin = (e.t - begin_).count() / 1000;
    if (bin >= 0 && static_cast<std::size_t>(bin) < bins_.size()) {
      bins_[static_cast<std::size_t>(bin)] += e.p == Polarity::kOn ? 1 : -1;
    }
  }
}

EventStats EventStatsAccumulator::finish() const {
  EventStats s;
  s.on = on_;
  s.off = off_;
  s.events = on_ + off_;
  s.duration_s = static_cast<double>(bins_.size()) * 1e-3;
  s.events_per_s = s.duration_s > 0 ? static_cast<double>(s.events) / s.duration_s : 0;
  s.on_off_ratio = off_ > 0 ? static_cast<double>(on_) / static_cast<double>(off_) : 0;
  s.flicker_fraction = band_power_fraction(bins_, 1000.0, 99, 101, 2, 500, &s.peak_hz);
  return s;
}

}  // namespace evfuse::sim
