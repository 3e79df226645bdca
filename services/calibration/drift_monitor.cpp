#include "drift_monitor.hpp"

namespace evfuse::calibration {

const char* to_string(DriftState s) {
  return s == DriftState::kOk ? "ok" : (s == DriftState::kDrift ? "drift" : "none");
}

void DriftMonitor::published() {
  state_ = DriftState::kOk;
  baseline_.reset();
  low_checks_ = 0;
}

DriftVerdict DriftMonitor::process(const std::optional<calib::AlignmentScore>& s) {
  if (!s || state_ == DriftState::kNone) return DriftVerdict::kIgnored;
  score_ = s->score;
  if (!baseline_) {
    baseline_ = s->score;
    return DriftVerdict::kBaseline;
  }
  if (s->score >= p_.drift_ratio * *baseline_) {
    low_checks_ = 0;
    if (state_ != DriftState::kDrift) return DriftVerdict::kAligned;
    state_ = DriftState::kOk;
    return DriftVerdict::kRecovered;
  }
  if (++low_checks_ < p_.confirm || state_ == DriftState::kDrift) return DriftVerdict::kLow;
  state_ = DriftState::kDrift;
  return DriftVerdict::kDrift;
}

}  // namespace evfuse::calibration
