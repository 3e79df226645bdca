#pragma once
/// @file
/// @brief evfuse/events/packets and evfuse/events/triggers samples <-> domain events.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "evfuse/core/event.hpp"
#include "evfuse/events/packetizer.hpp"
#include "evfuse/msg/EventPacketPubSubTypes.h"
#include "evfuse/msg/TriggersPubSubTypes.h"
#include "evfuse/wire/header.hpp"

namespace evfuse::wire {

/// @brief What a packet says besides its events.
struct PacketInfo {
  Meta meta;                  ///< stamp = common-clock time of t_begin
  Microseconds t_begin{};     ///< sensor time, inclusive
  Microseconds t_end{};       ///< sensor time, exclusive
  SensorSize geometry{};      ///< the sensor's size
  std::uint32_t dropped = 0;  ///< events the driver could not publish since the previous packet
};

/// @brief Fills a (loaned, uninitialised) packet from a slice of at most
/// kEventPacketCapacity events.
void to_msg(const events::Slice& slice, SensorSize geometry, const Meta& meta,
            std::uint32_t dropped, msg::EventPacket& out);

/// @brief Appends a packet's events to `out` and returns what it says; nullopt (appending
/// nothing) when it is malformed: more than kEventPacketCapacity events, or a geometry of 0 or
/// above 65535 pixels.
std::optional<PacketInfo> from_msg(const msg::EventPacket& packet, std::vector<Event>& out);

/// @brief Fills a trigger packet with up to kTriggerPacketCapacity edges; returns how many.
std::size_t to_msg(std::span<const TriggerEvent> edges, const Meta& meta, msg::TriggerPacket& out);

/// @brief Appends a trigger packet's edges to `out`; nullopt (appending nothing) when its count
/// exceeds kTriggerPacketCapacity.
std::optional<Meta> from_msg(const msg::TriggerPacket& packet, std::vector<TriggerEvent>& out);

}  // namespace evfuse::wire
