#pragma once
/// @file
/// @brief The calibration service's intake: a sliding window of RGB frames (mapped onto event
/// sensor time through the packets' stamps) and sorted events, its restart when the sensor
/// timeline goes back, and the data of one calibration or drift check cut from it.

#include <cstdint>
#include <deque>
#include <memory>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/calib/alignment_scorer.hpp"
#include "evfuse/core/event.hpp"
#include "evfuse/core/time.hpp"
#include "evfuse/core/time_map.hpp"

namespace evfuse::calibration {

/// @brief The data of one calibration (or drift check), owned by its worker.
struct Job {
  std::vector<calib::TimedFrame> frames;  ///< time-ordered
  std::vector<Event> events;              ///< sorted, covering the frames
  std::uint64_t stamp_ns = 0;             ///< common-clock stamp of the newest frame
  SensorSize sensor{};
  cv::Size rgb_size;
};

/// @brief Window settings (from `schedule:` and `input:`).
struct WindowParams {
  Nanoseconds window{0};           ///< span of data per calibration
  double max_fps = 25;             ///< RGB frames kept per second at most
  Nanoseconds rgb_time_offset{0};  ///< added to RGB stamps before mapping to sensor time
  std::size_t max_pending = 16;    ///< RGB frames waiting for a newer packet, at most
};

/// @brief What one add_packet() did.
struct PacketIntake {
  bool restarted = false;    ///< sensor time went back by more than 1 s: buffers restarted
  std::size_t accepted = 0;  ///< events added (those older than the newest buffered are not)
};

/// @brief Frames and events of the newest `window` (plus margins), in event sensor time.
class CalibrationWindow {
 public:
  explicit CalibrationWindow(WindowParams params);

  /// @brief Adds a packet: its header stamp, sensor span, geometry and events.
  PacketIntake add_packet(std::uint64_t stamp_ns, Microseconds t_begin, Microseconds t_end,
                          SensorSize sensor, std::span<const Event> events);
  /// @brief Queues an RGB frame (stamp on the common clock) until a newer packet maps it;
  /// returns how many of the oldest queued frames were dropped to keep max_pending.
  std::size_t add_frame(cv::Mat image, std::uint64_t stamp_ns);
  /// @brief Maps every queued frame older than the newest packet onto sensor time (frames
  /// closer than 0.9 / max_fps to the previous one are skipped); returns how many were kept.
  std::size_t map_pending();

  /// @brief True when the frames span the window (at least 3 frames).
  bool full() const;
  /// @brief The newest window's frames and the events from 100 ms before its first frame.
  /// Requires full().
  std::shared_ptr<Job> make_job() const;
  /// @brief The newest `frames` frames (or fewer) and the events from `event_margin` before the
  /// first of them; nullopt with fewer than 3 frames.
  std::optional<Job> make_check(std::size_t frames, Microseconds event_margin) const;

  std::size_t frames() const { return frames_.size(); }
  std::size_t events() const { return events_.size(); }
  std::size_t pending() const { return pending_.size(); }
  SensorSize sensor() const { return sensor_; }
  cv::Size rgb_size() const { return rgb_size_; }
  /// @brief Frames mapped since the start (over restarts).
  std::uint64_t frames_mapped() const { return frames_mapped_; }
  /// @brief Sensor time of the first mapped frame (for the log).
  Microseconds first_frame_t() const { return first_frame_t_; }

 private:
  void restart(std::uint64_t stamp_ns);
  void trim();

  WindowParams p_;
  TimeMap map_;
  std::vector<Event> events_;
  std::deque<std::pair<cv::Mat, std::uint64_t>> pending_;
  std::deque<calib::TimedFrame> frames_;
  std::deque<std::uint64_t> frame_stamps_;
  SensorSize sensor_{};
  cv::Size rgb_size_;
  Microseconds newest_t_{0};
  Microseconds first_frame_t_{0};
  std::uint64_t frames_mapped_ = 0;
};

}  // namespace evfuse::calibration
