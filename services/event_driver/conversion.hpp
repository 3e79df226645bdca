#pragma once
/// @file
/// @brief Domain events -> evfuse/events/packets and evfuse/events/triggers samples.

#include <cstdint>
#include <span>

#include "evfuse/core/event.hpp"
#include "evfuse/events/packetizer.hpp"
#include "evfuse/msg/EventPacketPubSubTypes.h"
#include "evfuse/msg/TriggersPubSubTypes.h"

namespace evfuse::event_driver {

/// @brief Header fields shared by both topics.
struct Stamp {
  Timestamp time{};
  std::uint64_t seq = 0;
  std::uint32_t sensor_id = 0;
};

/// @brief Fills a (loaned, uninitialised) packet from a slice; `dropped` = events lost before it.
void to_msg(const events::Slice& slice, SensorSize geometry, const Stamp& stamp,
            std::uint32_t dropped, msg::EventPacket& out);

/// @brief Fills a trigger packet with up to EVFUSE_TRIGGER_PACKET_CAPACITY edges; returns how many.
std::size_t to_msg(std::span<const TriggerEvent> edges, const Stamp& stamp,
                   msg::TriggerPacket& out);

}  // namespace evfuse::event_driver
