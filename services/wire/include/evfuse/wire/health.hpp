#pragma once
/// @file
/// @brief evfuse/health samples <-> the domain record of one service's status.

#include <cstdint>
#include <string>

#include "evfuse/core/time.hpp"
#include "evfuse/msg/HealthPubSubTypes.h"
#include "evfuse/wire/header.hpp"

namespace evfuse::wire {

/// @brief One health sample: a service's status over its last window.
struct HealthReport {
  Meta meta;
  std::string service;  ///< instance name (at most 64 characters on the wire)
  std::string state;    ///< starting | running | degraded | stopping (at most 16)
  double period_s = 0;
  double rate_hz = 0;
  double latency_p50_ms = 0;
  double latency_p99_ms = 0;
  std::uint64_t processed = 0, drops = 0, errors = 0, overwritten = 0;
  std::string detail;  ///< "key=value ..." (at most 255 characters)
};

/// @brief Fills a sample; longer strings are cut to the IDL bounds.
void to_msg(const HealthReport& r, msg::ServiceHealth& out);
/// @brief Reads a sample.
HealthReport from_msg(const msg::ServiceHealth& m);

}  // namespace evfuse::wire
