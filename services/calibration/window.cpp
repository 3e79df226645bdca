#include "window.hpp"

#include <algorithm>

namespace evfuse::calibration {

namespace {

Microseconds to_us(Nanoseconds d) { return std::chrono::duration_cast<Microseconds>(d); }

Microseconds frame_period(double fps, double fraction) {
  return to_us(
      std::chrono::duration_cast<Nanoseconds>(std::chrono::duration<double>(fraction / fps)));
}

std::vector<Event>::const_iterator first_at(const std::vector<Event>& sorted, Microseconds t) {
  return std::lower_bound(sorted.begin(), sorted.end(), t,
                          [](const Event& e, Microseconds x) { return e.t < x; });
}

}  // namespace

CalibrationWindow::CalibrationWindow(WindowParams params) : p_(params) {}

PacketIntake CalibrationWindow::add_packet(std::uint64_t stamp_ns, Microseconds t_begin,
                                           Microseconds t_end, SensorSize sensor,
                                           std::span<const Event> events) {
  PacketIntake r;
  sensor_ = sensor;
  if (t_begin + Microseconds(1'000'000) < newest_t_) {
    restart(stamp_ns);
    r.restarted = true;
  }
  map_.add(stamp_ns, t_begin);
  const Microseconds last = events_.empty() ? Microseconds(0) : events_.back().t;
  for (const Event& e : events) {
    if (e.t < last) continue;  // keeps the buffer sorted
    events_.push_back(e);
    ++r.accepted;
  }
  newest_t_ = std::max(newest_t_, t_end);
  trim();
  return r;
}

// RGB frames still waiting for a packet belong to the old timeline unless they are at most a
// second older than the first packet of the new one.
void CalibrationWindow::restart(std::uint64_t stamp_ns) {
  map_.reset();
  events_.clear();
  frames_.clear();
  frame_stamps_.clear();
  newest_t_ = Microseconds(0);
  while (!pending_.empty() && pending_.front().second + 1'000'000'000ULL < stamp_ns) {
    pending_.pop_front();
  }
}

std::size_t CalibrationWindow::add_frame(cv::Mat image, std::uint64_t stamp_ns) {
  pending_.emplace_back(std::move(image), stamp_ns);
  std::size_t dropped = 0;
  while (pending_.size() > p_.max_pending) {
    pending_.pop_front();
    ++dropped;
  }
  return dropped;
}

std::size_t CalibrationWindow::map_pending() {
  const Microseconds min_gap = frame_period(p_.max_fps, 0.9);
  std::size_t kept = 0;
  while (!pending_.empty() && map_.newest_stamp() >= pending_.front().second) {
    auto [img, stamp] = std::move(pending_.front());
    pending_.pop_front();
    const Microseconds t = *map_.to_sensor(stamp) + to_us(p_.rgb_time_offset);
    if (!frames_.empty() && t < frames_.back().t + min_gap) continue;  // max_fps
    rgb_size_ = img.size();
    if (frames_mapped_++ == 0) first_frame_t_ = t;
    frames_.push_back({std::move(img), t});
    frame_stamps_.push_back(stamp);
    ++kept;
  }
  return kept;
}

void CalibrationWindow::trim() {
  const Microseconds keep = newest_t_ - to_us(p_.window) - Microseconds(1'000'000);
  while (!frames_.empty() && frames_.front().t < keep) {
    frames_.pop_front();
    frame_stamps_.pop_front();
  }
  const Microseconds ev_keep = keep - Microseconds(100'000);
  if (!events_.empty() && events_.front().t < ev_keep - Microseconds(500'000)) {
    events_.erase(events_.begin(), first_at(events_, ev_keep));
  }
}

bool CalibrationWindow::full() const {
  return frames_.size() >= 3 &&
         frames_.back().t - frames_.front().t + frame_period(p_.max_fps, 1.0) >= to_us(p_.window);
}

std::shared_ptr<Job> CalibrationWindow::make_job() const {
  auto job = std::make_shared<Job>();
  const Microseconds from = frames_.back().t - to_us(p_.window);
  for (const auto& f : frames_) {
    if (f.t >= from) job->frames.push_back(f);
  }
  job->stamp_ns = frame_stamps_.back();
  job->events.assign(first_at(events_, job->frames.front().t - Microseconds(100'000)),
                     events_.cend());
  job->sensor = sensor_;
  job->rgb_size = rgb_size_;
  return job;
}

std::optional<Job> CalibrationWindow::make_check(std::size_t frames,
                                                 Microseconds event_margin) const {
  if (frames_.size() < 3) return std::nullopt;
  const std::size_t n = std::min(frames_.size(), frames);
  Job j;
  j.frames.assign(frames_.end() - static_cast<std::ptrdiff_t>(n), frames_.end());
  j.events.assign(first_at(events_, j.frames.front().t - event_margin), events_.cend());
  j.stamp_ns = frame_stamps_.back();
  j.sensor = sensor_;
  j.rgb_size = rgb_size_;
  return j;
}

}  // namespace evfuse::calibration
