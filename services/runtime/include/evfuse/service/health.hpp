#pragma once
/// @file
/// @brief Counters a service updates on its hot path; the runtime turns them into periodic
/// evfuse/health samples (rate, latency percentiles, drops, errors, overwritten samples).

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "evfuse/core/time.hpp"

namespace evfuse::service {

/// @brief One health window, as published.
struct HealthSnapshot {
  double period_s = 0;
  double rate_hz = 0;
  double latency_p50_ms = 0;
  double latency_p99_ms = 0;
  std::uint64_t processed = 0;
  std::uint64_t drops = 0;
  std::uint64_t errors = 0;
  std::uint64_t overwritten = 0;
  bool degraded = false;  ///< drops, errors or overwritten samples grew in this window, or
                          ///< the service marked itself impaired
  std::string detail;     ///< service-specific counters, "key=value ..."
};

/// @brief Thread-safe counters. Latency samples beyond 4096 per window are subsampled.
class HealthCounters {
 public:
  void add_processed(std::uint64_t n = 1) { processed_.fetch_add(n, std::memory_order_relaxed); }
  void add_drops(std::uint64_t n = 1) { drops_.fetch_add(n, std::memory_order_relaxed); }
  void add_errors(std::uint64_t n = 1) { errors_.fetch_add(n, std::memory_order_relaxed); }
  void set_overwritten(std::uint64_t total) { overwritten_.store(total); }
  /// @brief Service-specific counters for the next samples, "key=value ..." (<= 255 chars).
  void set_detail(std::string detail);
  /// @brief While set, every window reports the service degraded (e.g. its camera is gone).
  void set_impaired(bool impaired) { impaired_.store(impaired); }
  /// @brief Records a capture-to-output latency.
  void record_latency(Nanoseconds latency);
  /// @brief Closes the current window of length `period` and starts a new one.
  HealthSnapshot snapshot(Nanoseconds period);

 private:
  std::atomic<std::uint64_t> processed_{0}, drops_{0}, errors_{0}, overwritten_{0};
  std::atomic<bool> impaired_{false};
  std::string detail_;
  std::mutex mutex_;
  std::vector<double> latencies_ms_;
  std::uint64_t latency_seen_ = 0;
  HealthSnapshot last_;
};

}  // namespace evfuse::service
