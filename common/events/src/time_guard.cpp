#include "evfuse/events/time_guard.hpp"

#include <stdexcept>

namespace evfuse::events {

config::Issues TimeGuard::Params::validate() const {
  config::Issues issues;
  auto s = [](Microseconds d) { return static_cast<double>(d.count()) / 1e6; };
  config::require_range(issues, "time_guard.clamp_back_s", s(clamp_back), 0, 1);
  config::require_range(issues, "time_guard.max_jump_s", s(max_jump), 1e-3, 3600);
  config::require_range(issues, "time_guard.confirm_s", s(confirm), 1e-4, 60);
  return issues;
}

TimeGuard::TimeGuard(const Params& params) : params_(params) {
  if (const auto issues = params_.validate(); !issues.empty()) {
    throw std::invalid_argument(issues.front().key + ": " + issues.front().message);
  }
}

bool TimeGuard::near_horizon(Microseconds t) const {
  return t >= horizon_ - params_.clamp_back && t <= horizon_ + params_.max_jump;
}

void TimeGuard::accept(Event e, std::vector<Event>& out) {
  if (started_ && e.t < horizon_) {
    ++stats_.clamped;
    e.t = horizon_;
  }
  started_ = true;
  horizon_ = e.t;
  out.push_back(e);
}

void TimeGuard::reject_held() {
  stats_.rejected += held_.size();
  held_.clear();
}

void TimeGuard::hold(const Event& e, std::vector<Event>& out) {
  if (!held_.empty() &&
      (e.t < held_.back().t - params_.clamp_back || e.t > held_.back().t + params_.max_jump)) {
    reject_held();  // the held run is not a consistent timeline
  }
  held_.push_back(e);
  if (held_.back().t - held_.front().t < params_.confirm) return;
  const Microseconds first = held_.front().t + offset_;
  if (first > horizon_) {
    ++stats_.gaps;
  } else {
    ++stats_.restarts;
    offset_ += horizon_ - first + Microseconds(1);
  }
  for (Event h : held_) {
    h.t += offset_;
    accept(h, out);
  }
  held_.clear();
}

std::size_t TimeGuard::process(std::span<const Event> in, std::vector<Event>& out) {
  const std::size_t before = out.size();
  for (Event e : in) {
    const Microseconds t = e.t + offset_;
    if (!started_ || near_horizon(t)) {
      reject_held();
      e.t = t;
      accept(e, out);
    } else {
      hold(e, out);
    }
  }
  return out.size() - before;
}

}  // namespace evfuse::events
