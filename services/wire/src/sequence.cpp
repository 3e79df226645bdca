#include "evfuse/wire/sequence.hpp"

namespace evfuse::wire {

SequenceResult SequenceTracker::process(std::uint64_t seq) {
  ++received_;
  SequenceResult r;
  if (!have_) {
    r.step = SequenceStep::kFirst;
  } else if (seq == next_) {
    r.step = SequenceStep::kNext;
  } else if (seq == next_ - 1) {
    ++duplicates_;
    return {SequenceStep::kDuplicate, 0};
  } else if (const std::uint64_t ahead = seq - next_;
             seq != 0 && ahead < (std::uint64_t{1} << 63)) {
    r = {SequenceStep::kGap, ahead};
    ++gaps_;
  } else if (const std::uint64_t behind = next_ - 1 - seq; seq != 0 && behind <= window_) {
    ++late_;
    return {SequenceStep::kLate, 0};
  } else {
    r = {SequenceStep::kRestart, seq};
    ++restarts_;
  }
  missing_ += r.missing;
  have_ = true;
  next_ = seq + 1;
  return r;
}

}  // namespace evfuse::wire
