#include "evfuse/service/health.hpp"

#include "evfuse/core/stats.hpp"

#include <algorithm>
#include <cmath>

namespace evfuse::service {

namespace {
constexpr std::size_t kMaxLatencySamples = 4096;

}  // namespace

void HealthCounters::record_latency(Nanoseconds latency) {
  std::lock_guard lock(mutex_);
  ++latency_seen_;
  const double ms = std::chrono::duration<double, std::milli>(latency).count();
  if (latencies_ms_.size() < kMaxLatencySamples) {
    latencies_ms_.push_back(ms);
  } else {
    latencies_ms_[latency_seen_ % kMaxLatencySamples] = ms;
  }
}

void HealthCounters::set_detail(std::string detail) {
  std::lock_guard lock(mutex_);
  detail_ = std::move(detail);
}

HealthSnapshot HealthCounters::snapshot(Nanoseconds period) {
  HealthSnapshot s;
  s.period_s = std::chrono::duration<double>(period).count();
  s.processed = processed_.load();
  s.drops = drops_.load();
  s.errors = errors_.load();
  s.overwritten = overwritten_.load();
  s.rate_hz = s.period_s > 0 ? static_cast<double>(s.processed - last_.processed) / s.period_s : 0;
  {
    std::lock_guard lock(mutex_);
    s.latency_p50_ms = quantile(latencies_ms_, 0.5);
    s.latency_p99_ms = quantile(latencies_ms_, 0.99);
    latencies_ms_.clear();
    latency_seen_ = 0;
    s.detail = detail_;
  }
  s.degraded = s.drops > last_.drops || s.errors > last_.errors ||
               s.overwritten > last_.overwritten || impaired_.load();
  last_ = s;
  return s;
}

}  // namespace evfuse::service
