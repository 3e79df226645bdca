#include "evfuse/io/event_source.hpp"

#include <algorithm>

namespace evfuse::io {

Result<std::unique_ptr<FileEventSource>> FileEventSource::open(const Params& params) {
  std::unique_ptr<FileEventSource> s(new FileEventSource(params));
  if (Status st = s->reader_.open(params.path, params.format); !st) return st.error();
  s->geometry_ = params.geometry.width > 0 ? params.geometry : s->reader_.geometry();
  if (s->geometry_.width == 0 || s->geometry_.height == 0) {
    const auto& problems = s->reader_.header().problems;
    const auto bad = std::find_if(problems.begin(), problems.end(), [](const std::string& p) {
      return p.find("sensor") != std::string::npos;
    });
    return Error{params.path.string() +
                 (bad == problems.end()
                      ? std::string(": the file does not state the sensor geometry")
                      : ": header field " + *bad) +
                 "; set the geometry in the config"};
  }
  return s;
}

std::string FileEventSource::describe() const {
  return "file " + params_.path.string() + " (" + std::string(to_string(reader_.format())) + ", " +
         std::to_string(geometry_.width) + "x" + std::to_string(geometry_.height) +
         (params_.loop ? ", loop" : "") + ")";
}

void FileEventSource::shift(std::vector<Event>& events, std::vector<TriggerEvent>& triggers,
                            std::size_t first_event, std::size_t first_trigger) {
  if (events.size() > first_event && !seen_any_) {
    seen_any_ = true;
    first_t_ = events[first_event].t;
  }
  for (std::size_t i = first_event; i < events.size(); ++i) events[i].t += offset_;
  for (std::size_t i = first_trigger; i < triggers.size(); ++i) triggers[i].t += offset_;
  if (events.size() > first_event) last_t_ = events.back().t;
}

Result<bool> FileEventSource::next(std::vector<Event>& events,
                                   std::vector<TriggerEvent>& triggers) {
  const std::size_t e0 = events.size();
  const std::size_t t0 = triggers.size();
  auto n = reader_.read_next(events, triggers, params_.chunk_bytes);
  if (!n) return n.error();
  shift(events, triggers, e0, t0);
  if (n.value() > 0) return true;
  ++passes_;
  if (!params_.loop || !seen_any_) return events.size() > e0 || triggers.size() > t0;
  errors_before_ += reader_.stats().errors;
  if (Status st = reader_.rewind(); !st) return st.error();
  offset_ = last_t_ + Microseconds(1000) - first_t_;
  return true;
}

}  // namespace evfuse::io
