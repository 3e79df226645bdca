#include "conversion.hpp"

#include <algorithm>

namespace evfuse::event_driver {

namespace {
void fill_header(const Stamp& s, msg::SampleHeader& h) {
  h.stamp_ns(to_wire_ns(s.time));
  h.seq(s.seq);
  h.sensor_id(s.sensor_id);
  h.reserved(0);
}
}  // namespace

void to_msg(const events::Slice& slice, SensorSize geometry, const Stamp& stamp,
            std::uint32_t dropped, msg::EventPacket& out) {
  fill_header(stamp, out.header());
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

std::size_t to_msg(std::span<const TriggerEvent> edges, const Stamp& stamp,
                   msg::TriggerPacket& out) {
  fill_header(stamp, out.header());
  const std::size_t n = std::min<std::size_t>(edges.size(), EVFUSE_TRIGGER_PACKET_CAPACITY);
  out.count(static_cast<std::uint32_t>(n));
  for (std::size_t i = 0; i < n; ++i) {
    out.edges()[i].t_us(edges[i].t.count());
    out.edges()[i].channel(edges[i].channel);
    out.edges()[i].value(edges[i].value);
  }
  return n;
}

}  // namespace evfuse::event_driver
