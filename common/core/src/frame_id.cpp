#include "evfuse/core/frame_id.hpp"

namespace evfuse {

std::uint64_t FrameIdUnwrapper::forward_distance(std::uint64_t from, std::uint64_t to) const {
  if (p_.bits >= 64) return to - from;
  const std::uint64_t modulus = std::uint64_t{1} << p_.bits;
  const std::uint64_t raw = (to - from) & (modulus - 1);
  // Ids crossing 0 skip it when the counter never produces 0.
  return (p_.zero_is_invalid && to < from && raw > 0) ? raw - 1 : raw;
}

FrameIdStep FrameIdUnwrapper::next(std::uint64_t id) {
  FrameIdStep step;
  if (!have_) {
    step.sequence = started_ ? ++sequence_ : sequence_;
    step.restarted = started_;
    restarts_ += started_ ? 1 : 0;
    started_ = have_ = true;
    last_id_ = id;
    return step;
  }
  const std::uint64_t d = forward_distance(last_id_, id);
  if (d == 0 || d > p_.max_gap) {
    step.restarted = true;
    ++restarts_;
  } else {
    step.lost = d - 1;
    step.wrapped = id < last_id_;
    lost_ += step.lost;
    wraps_ += step.wrapped ? 1 : 0;
    sequence_ += step.lost;
  }
  step.sequence = ++sequence_;
  last_id_ = id;
  return step;
}

}  // namespace evfuse
