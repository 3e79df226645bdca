#include "evfuse/core/clock_offset.hpp"

namespace evfuse {

Timestamp ClockOffsetEstimator::map(Nanoseconds device, Timestamp host_arrival) {
  const Nanoseconds o = host_arrival.time_since_epoch() - device;
  window_.push_back(o);
  while (!minima_.empty() && minima_.back() > o) minima_.pop_back();
  minima_.push_back(o);
  if (window_.size() > p_.window) {
    if (window_.front() == minima_.front()) minima_.pop_front();
    window_.pop_front();
  }
  offset_ = minima_.front();
  return Timestamp{device + offset_};
}

void ClockOffsetEstimator::reset() {
  window_.clear();
  minima_.clear();
  offset_ = Nanoseconds{0};
}

}  // namespace evfuse
