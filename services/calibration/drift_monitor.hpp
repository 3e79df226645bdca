#pragma once
/// @file
/// @brief Drift of the published calibration: the first alignment score after a publication is
/// the baseline; `confirm` consecutive scores below drift_ratio x baseline report drift, and one
/// score back above it clears the report.

#include <cstdint>
#include <optional>

#include "evfuse/calib/alignment_scorer.hpp"

namespace evfuse::calibration {

/// @brief Where the published transform stands.
enum class DriftState : std::uint8_t {
  kNone,   ///< nothing published yet
  kOk,     ///< published, aligned (or no baseline yet)
  kDrift,  ///< published, but the alignment dropped
};

/// @brief "none", "ok", "drift".
const char* to_string(DriftState s);

/// @brief What one score did.
enum class DriftVerdict : std::uint8_t {
  kIgnored,    ///< no score (no traffic) or nothing published
  kBaseline,   ///< the score became the baseline
  kAligned,    ///< at or above the threshold
  kRecovered,  ///< back above the threshold after a drift report
  kLow,        ///< below the threshold, not (yet) confirmed or already reported
  kDrift,      ///< the confirm-th low score in a row: drift is reported now
};

/// @brief The state machine; the scores come from calib::AlignmentScorer.
class DriftMonitor {
 public:
  /// @brief Settings (from `monitor:`).
  struct Params {
    double drift_ratio = 0.5;  ///< a score < drift_ratio x baseline is low
    int confirm = 2;           ///< consecutive low scores before drift is reported
  };

  explicit DriftMonitor(Params params) : p_(params) {}

  /// @brief A new transform was published: state kOk, the next score becomes the baseline.
  void published();
  /// @brief Judges one score.
  DriftVerdict process(const std::optional<calib::AlignmentScore>& score);

  DriftState state() const { return state_; }
  double score() const { return score_; }  ///< the newest score (0 before the first)
  std::optional<double> baseline() const { return baseline_; }
  int low_checks() const { return low_checks_; }

 private:
  Params p_;
  DriftState state_ = DriftState::kNone;
  double score_ = 0;
  std::optional<double> baseline_;
  int low_checks_ = 0;
};

}  // namespace evfuse::calibration
