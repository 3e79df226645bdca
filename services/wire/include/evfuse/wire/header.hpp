#pragma once
/// @file
/// @brief The header every evfuse sample carries, as a domain value.

#include <cstdint>

#include "evfuse/core/time.hpp"
#include "evfuse/msg/HeaderPubSubTypes.h"

namespace evfuse::wire {

/// @brief Capture time on the common clock, per-writer sequence number, sensor id.
struct Meta {
  Timestamp stamp{};
  std::uint64_t seq = 0;
  std::uint32_t sensor_id = 0;

  friend bool operator==(const Meta&, const Meta&) = default;
};

/// @brief Fills every header field (the padding word with 0).
void to_msg(const Meta& meta, msg::SampleHeader& out);
/// @brief Reads a header.
Meta from_msg(const msg::SampleHeader& header);

}  // namespace evfuse::wire
