#include "evfuse/events/packetizer.hpp"

#include <stdexcept>

namespace evfuse::events {

config::Issues Packetizer::Params::validate() const {
  config::Issues issues;
  config::require_range(issues, "packets.duration_s", static_cast<double>(duration.count()) / 1e6,
                        1e-6, 1.0);
  config::require_range(issues, "packets.max_events", static_cast<double>(max_events), 1, 65536);
  return issues;
}

Packetizer::Packetizer(const Params& params) : params_(params) {
  if (const auto issues = params_.validate(); !issues.empty()) {
    throw std::invalid_argument(issues.front().key + ": " + issues.front().message);
  }
  pending_.reserve(params_.max_events);
}

}  // namespace evfuse::events
