#include "frames_at_stamps.hpp"

#include <algorithm>
#include <optional>
#include <string>

#include "evfuse/io/event_source.hpp"

namespace evfuse::cli {

namespace {

Timestamp stamp_of(Microseconds t) { return Timestamp(std::chrono::duration_cast<Nanoseconds>(t)); }

}  // namespace

Result<RenderCounts> render_at_stamps(const std::filesystem::path& events,
                                      const event_frames::Params& params,
                                      const std::vector<Microseconds>& stamps,
                                      const event_frames::FrameBuilder::Sink& sink,
                                      const std::function<bool()>& stop) {
  io::FileEventSource::Params sp;
  sp.path = events;
  auto source = io::FileEventSource::open(sp);
  if (!source) return source.error();
  const auto g = (*source)->geometry();
  if (g.width != params.sensor.width || g.height != params.sensor.height) {
    return Error{events.string() + ": sensor " + std::to_string(g.width) + "x" +
                 std::to_string(g.height) + ", the config's sensor is " +
                 std::to_string(params.sensor.width) + "x" + std::to_string(params.sensor.height)};
  }
  event_frames::FrameBuilder builder(params);
  std::vector<Event> packet;
  std::vector<TriggerEvent> triggers;
  std::optional<Microseconds> begin;
  for (bool more = true; more && !stop();) {
    packet.clear();
    auto r = (*source)->next(packet, triggers);
    if (!r) return r.error();
    more = *r;
    triggers.clear();
    if (packet.empty()) continue;
    if (!begin) {
      begin = packet.front().t;
      builder.process(stamp_of(*begin), *begin, *begin, {}, sink);
      for (const Microseconds t : stamps) builder.request(stamp_of(t));
    }
    const Microseconds end = packet.back().t + Microseconds(1);
    builder.process(stamp_of(*begin), *begin, end, packet, sink);
    begin = end;
  }
  if (!begin) return Error{events.string() + ": no events"};
  if (!stop()) {
    const Microseconds last = stamps.empty() ? *begin : stamps.back() + Microseconds(1);
    builder.process(stamp_of(*begin), *begin, std::max(*begin, last), {}, sink);
  }
  return RenderCounts{builder.counts().events, builder.counts().kept, (*source)->errors()};
}

}  // namespace evfuse::cli
