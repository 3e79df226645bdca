#include "evfuse/wire/event_packet.hpp"

#include <algorithm>

namespace evfuse::wire {

void to_msg(const events::Slice& slice, SensorSize geometry, const Meta& meta,
            std::uint32_t dropped, msg::EventPacket& out) {
  to_msg(meta, out.header());
  out.t_begin_us(slice.t_begin.count());
  out.t_end_us(slice.t_end.count());
  out.width(geometry.width);
  out.height(geometry.height);
  out.count(static_cast<std::uint32_t>(slice.events.size()));
  out.dropped(dropped);
  auto& dst = out.events();
  for (std::size_t i = 0; i < slice.events.size(); ++i) {
    const Event& e = slice.events[i];
    msg::CdEvent& d = dst[i];
    d.t_us(e.t.count());
    d.x(e.x);
    d.y(e.y);
    d.polarity(static_cast<std::uint8_t>(e.p));
  }
}

std::optional<PacketInfo> from_msg(const msg::EventPacket& packet, std::vector<Event>& out) {
  // Every field is read once: a data-sharing writer may reuse the sample while it is copied (the
  // reader then discards the copy), so a second read of `count` could exceed the first.
  const std::uint32_t count = packet.count();
  const auto fits = [](std::uint32_t v) { return v > 0 && v <= 65535; };
  const std::uint32_t width = packet.width(), height = packet.height();
  if (count > EVFUSE_EVENT_PACKET_CAPACITY || !fits(width) || !fits(height)) return std::nullopt;
  const auto& src = packet.events();
  const std::size_t base = out.size();
  out.resize(base + count);
  for (std::uint32_t i = 0; i < count; ++i) {
    const msg::CdEvent& e = src[i];
    out[base + i] = Event{Microseconds(e.t_us()), e.x(), e.y(),
                          e.polarity() != 0 ? Polarity::kOn : Polarity::kOff};
  }
  return PacketInfo{from_msg(packet.header()),
                    Microseconds(packet.t_begin_us()),
                    Microseconds(packet.t_end_us()),
                    {static_cast<std::uint16_t>(width), static_cast<std::uint16_t>(height)},
                    packet.dropped()};
}

std::size_t to_msg(std::span<const TriggerEvent> edges, const Meta& meta, msg::TriggerPacket& out) {
  to_msg(meta, out.header());
  const std::size_t n = std::min<std::size_t>(edges.size(), EVFUSE_TRIGGER_PACKET_CAPACITY);
  out.count(static_cast<std::uint32_t>(n));
  for (std::size_t i = 0; i < n; ++i) {
    out.edges()[i].t_us(edges[i].t.count());
    out.edges()[i].channel(edges[i].channel);
    out.edges()[i].value(edges[i].value);
  }
  return n;
}

std::optional<Meta> from_msg(const msg::TriggerPacket& packet, std::vector<TriggerEvent>& out) {
  const std::uint32_t count = packet.count();  // read once, as for event packets
  if (count > EVFUSE_TRIGGER_PACKET_CAPACITY) return std::nullopt;
  for (std::uint32_t i = 0; i < count; ++i) {
    const auto& e = packet.edges()[i];
    out.push_back({Microseconds(e.t_us()), e.channel(), e.value()});
  }
  return from_msg(packet.header());
}

}  // namespace evfuse::wire
