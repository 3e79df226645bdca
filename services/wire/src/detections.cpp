#include "evfuse/wire/detections.hpp"

#include <algorithm>

namespace evfuse::wire {

std::size_t to_msg(const DetectionList& list, msg::DetectionList& out) {
  to_msg(list.meta, out.header());
  out.source(list.source);
  const std::size_t n = std::min<std::size_t>(list.detections.size(), EVFUSE_MAX_DETECTIONS);
  out.count(static_cast<std::uint32_t>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const Detection& d = list.detections[i];
    msg::Detection& m = out.detections()[i];
    m.x(d.box.x);
    m.y(d.box.y);
    m.width(d.box.width);
    m.height(d.box.height);
    m.score(d.score);
    m.class_id(d.class_id);
  }
  return n;
}

std::optional<DetectionList> from_msg(const msg::DetectionList& m) {
  const std::uint32_t count = m.count();  // read once (see event_packet.cpp)
  if (count > EVFUSE_MAX_DETECTIONS) return std::nullopt;
  DetectionList list{from_msg(m.header()), m.source(), {}};
  list.detections.reserve(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    const msg::Detection& d = m.detections()[i];
    list.detections.push_back({{d.x(), d.y(), d.width(), d.height()}, d.score(), d.class_id()});
  }
  return list;
}

std::size_t to_msg(const FusedObjectList& list, msg::FusedObjectList& out) {
  to_msg(list.meta, out.header());
  const std::size_t n = std::min<std::size_t>(list.objects.size(), EVFUSE_MAX_OBJECTS);
  out.count(static_cast<std::uint32_t>(n));
  out.reserved(0);
  for (std::size_t i = 0; i < n; ++i) {
    const FusedObject& o = list.objects[i];
    msg::FusedObject& m = out.objects()[i];
    m.track_id(o.track_id);
    m.class_id(o.class_id);
    m.score(o.score);
    m.x(o.box.x);
    m.y(o.box.y);
    m.width(o.box.width);
    m.height(o.box.height);
    m.vx(o.vx);
    m.vy(o.vy);
    m.sources(o.sources);
    m.age(o.age);
  }
  return n;
}

std::optional<FusedObjectList> from_msg(const msg::FusedObjectList& m) {
  const std::uint32_t count = m.count();  // read once (see event_packet.cpp)
  if (count > EVFUSE_MAX_OBJECTS) return std::nullopt;
  FusedObjectList list{from_msg(m.header()), {}};
  list.objects.reserve(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    const msg::FusedObject& o = m.objects()[i];
    list.objects.push_back({o.track_id(),
                            o.class_id(),
                            o.score(),
                            {o.x(), o.y(), o.width(), o.height()},
                            o.vx(),
                            o.vy(),
                            o.sources(),
                            o.age()});
  }
  return list;
}

}  // namespace evfuse::wire
