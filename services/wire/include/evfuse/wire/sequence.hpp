#pragma once
/// @file
/// @brief Per-writer sequence numbers as a reader sees them: gaps, writer restarts, duplicates and
/// late samples, with totals for health and run reports.

#include <cstdint>

namespace evfuse::wire {

/// @brief How one sample's sequence number relates to the ones before it.
enum class SequenceStep : std::uint8_t {
  kFirst,      ///< the first sample seen
  kNext,       ///< exactly the expected number
  kGap,        ///< later than expected: `missing` samples were lost
  kRestart,    ///< back to 0, or far behind: the writer restarted (a new stream)
  kDuplicate,  ///< the same number as the previous sample
  kLate,       ///< a little behind the newest (within the reorder window): not a restart
};

/// @brief The outcome for one sample.
struct SequenceResult {
  SequenceStep step = SequenceStep::kFirst;
  std::uint64_t missing = 0;  ///< samples lost before this one (kGap, or kRestart when the new
                              ///< stream's first samples were missed)
};

/// @brief Tracks one writer's sequence numbers (which start at 0 and grow by 1 per sample;
/// unsigned wrap-around from 2^64 - 1 to 0 is a plain next step).
class SequenceTracker {
 public:
  /// @brief `reorder_window`: a number at most this far behind the newest is late, not a
  /// restart (a number 0 is always a restart, unless it repeats the previous sample).
  explicit SequenceTracker(std::uint64_t reorder_window = 16) : window_(reorder_window) {}

  /// @brief Classifies `seq` and updates the totals.
  SequenceResult process(std::uint64_t seq);
  /// @brief Forgets the stream (the next sample is kFirst); totals stay.
  void reset() { have_ = false; }

  std::uint64_t received() const { return received_; }
  std::uint64_t missing() const { return missing_; }  ///< samples lost, summed over gaps
  std::uint64_t gaps() const { return gaps_; }        ///< gap events
  std::uint64_t restarts() const { return restarts_; }
  std::uint64_t duplicates() const { return duplicates_; }
  std::uint64_t late() const { return late_; }

 private:
  std::uint64_t window_;
  bool have_ = false;
  std::uint64_t next_ = 0;
  std::uint64_t received_ = 0, missing_ = 0, gaps_ = 0, restarts_ = 0, duplicates_ = 0, late_ = 0;
};

}  // namespace evfuse::wire
