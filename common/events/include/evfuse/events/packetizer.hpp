#pragma once
/// @file
/// @brief Packetizer: cuts an event stream into consecutive sensor-time slices
/// [t0 + k D, t0 + (k+1) D) of at most `max_events` events, for evfuse/events/packets.

#include <cstddef>
#include <span>
#include <vector>

#include "evfuse/config/issues.hpp"
#include "evfuse/core/event.hpp"

namespace evfuse::events {

/// @brief One packet: its time span and events (a view, valid during the callback).
struct Slice {
  Microseconds t_begin{};  ///< inclusive
  Microseconds t_end{};    ///< exclusive
  std::span<const Event> events;
};

/// @brief Streams events (non-decreasing t) into slices. Empty slices are emitted too, so a
/// consumer always sees sensor time advance. A slice holding more than `max_events` events is
/// split: every part but the last ends just after its own last event.
class Packetizer {
 public:
  struct Params {
    Microseconds duration{1000};
    std::size_t max_events = 65536;
    config::Issues validate() const;
  };

  explicit Packetizer(const Params& params);

  /// @brief Adds events; calls emit(const Slice&) for every slice that is complete (an event at or
  /// after its end has been seen).
  template <class F>
  void push(std::span<const Event> in, F&& emit) {
    for (const Event& e : in) {
      if (!started_) start(e.t);
      while (e.t >= slice_end_) close_slice(emit);
      pending_.push_back(e);
      if (pending_.size() == params_.max_events) split(emit);
    }
  }

  /// @brief Emits the open slice (end of stream); the next push() starts a new time origin.
  template <class F>
  void flush(F&& emit) {
    if (started_) close_slice(emit);
    started_ = false;
  }

  /// @brief The first slice start after a flush()/construction (t of the first event).
  bool started() const { return started_; }

 private:
  void start(Microseconds t) {
    started_ = true;
    slice_begin_ = t;
    slice_end_ = t + params_.duration;
  }
  template <class F>
  void close_slice(F& emit) {
    emit(Slice{slice_begin_, slice_end_, pending_});
    pending_.clear();
    slice_begin_ = slice_end_;
    slice_end_ += params_.duration;
  }
  template <class F>
  void split(F& emit) {
    const Microseconds end = pending_.back().t + Microseconds(1);
    emit(Slice{slice_begin_, end, pending_});
    pending_.clear();
    slice_begin_ = end;
  }

  Params params_;
  bool started_ = false;
  Microseconds slice_begin_{};
  Microseconds slice_end_{};
  std::vector<Event> pending_;
};

}  // namespace evfuse::events
