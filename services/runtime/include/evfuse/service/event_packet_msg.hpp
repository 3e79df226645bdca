#pragma once
/// @file
/// @brief evfuse/events/packets sample -> domain events, shared by the services that consume
/// event packets (event_frames, calibration).

#include <vector>

#include "evfuse/core/event.hpp"
#include "evfuse/msg/EventPacketPubSubTypes.h"

namespace evfuse::service {

/// @brief Appends a packet's events; returns false (appending nothing) when it is malformed.
inline bool events_from_msg(const msg::EventPacket& packet, std::vector<Event>& out) {
  if (packet.count() > EVFUSE_EVENT_PACKET_CAPACITY) return false;
  const auto& src = packet.events();
  const std::size_t base = out.size();
  out.resize(base + packet.count());
  for (std::uint32_t i = 0; i < packet.count(); ++i) {
    const msg::CdEvent& e = src[i];
    out[base + i] = Event{Microseconds(e.t_us()), e.x(), e.y(),
                          e.polarity() != 0 ? Polarity::kOn : Polarity::kOff};
  }
  return true;
}

}  // namespace evfuse::service
