#pragma once
/// @file
/// @brief Conversion of health snapshots to the evfuse/health IDL type.

#include <string>

#include "evfuse/msg/HealthPubSubTypes.h"
#include "evfuse/service/health.hpp"

namespace evfuse::service {

/// @brief Fills an IDL ServiceHealth from a snapshot.
msg::ServiceHealth to_msg(const HealthSnapshot& s, const std::string& service,
                          const std::string& state, std::uint64_t seq);

}  // namespace evfuse::service
