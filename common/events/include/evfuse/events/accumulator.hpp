#pragma once
/// @file
/// @brief Accumulation of events into frames (cv::Mat): the paper's polarity image, the binary
/// image used by calibration, and an exponential time surface.
///
/// Window convention, shared by every function here: the frame at time T shows the events with
/// T - window <= t < T (start inclusive, end exclusive), so frames at a fixed period equal to
/// the window partition the stream exactly and an event at T belongs to the next frame.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/config/issues.hpp"
#include "evfuse/core/event.hpp"
#include "evfuse/core/time.hpp"

namespace evfuse::events {

/// @brief Which image an accumulator renders.
enum class FrameKind : std::uint8_t {
  kPolarity,     ///< CV_8UC1: 255 ON, 0 OFF, 127 no event; the last event at a pixel wins.
  kBinary,       ///< CV_8UC1: 255 where any event fell, else 0; then 3x3 dilation, 3x3 median.
  kTimeSurface,  ///< CV_32FC1: exp(-(T - t_last) / tau) of the pixel's last event, 0 if none.
};

/// @brief Pixel values of the polarity image.
inline constexpr std::uint8_t kPixelOn = 255;
inline constexpr std::uint8_t kPixelOff = 0;
inline constexpr std::uint8_t kPixelNone = 127;

/// @brief One rendered frame.
struct Frame {
  Microseconds t{};             ///< Frame time T; the window is [T - window, T).
  cv::Mat image;                ///< Sensor-sized, type per FrameKind.
  std::size_t event_count = 0;  ///< On-sensor events inside the window.
  bool complete = true;         ///< False when part of the window had already been discarded (a
                                ///< request older than the accumulator's retention).
};

/// @brief The events of a time-sorted span with window_end - window <= t < window_end.
std::span<const Event> events_in_window(std::span<const Event> sorted, Microseconds window_end,
                                        Microseconds window);

/// @brief Renders the paper's polarity image of `events` (all of them, in order; the last event
/// at a pixel wins). `image` is (re)allocated to the sensor size. Off-sensor events are ignored.
void render_polarity(std::span<const Event> events, SensorSize sensor, cv::Mat& image);

/// @brief Renders the calibration image: 255 at any event, 0 elsewhere, then a 3x3 dilation
/// (rectangular kernel) and a 3x3 median blur (border replicated).
void render_binary(std::span<const Event> events, SensorSize sensor, cv::Mat& image);

/// @brief Renders a time surface at frame time `t`: for the last event e at each pixel,
/// exp(-(t - e.t) / tau), negated for OFF events when `signed_polarity`; 0 where no event fell.
void render_time_surface(std::span<const Event> events, SensorSize sensor, Microseconds t,
                         Microseconds tau, bool signed_polarity, cv::Mat& image);

/// @brief Turns an event stream into frames at a fixed rate and/or at requested times.
///
/// push() takes time-sorted event spans. A frame at T is emitted as soon as the stream is known
/// to be complete before T: when an event with t >= T has been pushed, or flush(now) with
/// now >= T was called. Frames come out in increasing T, except that a request for a time the
/// stream has already passed comes out at the next call. Splitting the stream into different
/// packets changes only which call returns a frame, never its content.
///
/// Memory: the events of the last retention + window are buffered, 16 bytes each (at 30 Mev/s
/// and the default 100 ms retention, about 50 MB). Set retention to 0 when only fixed-rate
/// frames are used.
class Accumulator {
 public:
  /// @brief Configuration; keys are reported under "accumulator.".
  struct Params {
    SensorSize sensor{640, 480};
    FrameKind kind = FrameKind::kPolarity;
    Microseconds window{5'000};    ///< Paper: 5 ms.
    Microseconds period{0};        ///< Fixed-rate frames every period; 0 = requested times only.
    Microseconds phase{0};         ///< Fixed-rate frame times are phase + k * period; the first
                                   ///< one is the first such time after the first event.
    bool skip_empty = false;       ///< Do not emit fixed-rate frames with no event in the window.
    Microseconds tau{5'000};       ///< Time-surface decay constant.
    bool signed_polarity = false;  ///< Time surface: OFF events give negative values.
    Microseconds retention{100'000};  ///< How far behind the newest event a request may lie
                                      ///< and still see its whole window.

    /// @brief Range checks: sensor non-empty, window > 0, period >= 0, tau > 0, retention >= 0.
    config::Issues validate() const;
  };

  /// @brief Builds the accumulator; `params` must validate.
  explicit Accumulator(const Params& params);

  /// @brief Asks for a frame at `t` (e.g. an RGB exposure time). It is emitted by the first
  /// push() or flush() that finds the stream complete before t.
  void request(Microseconds t);
  /// @brief Asks for frames at each of `times` (any order).
  void request(std::span<const Microseconds> times);
  /// @brief Appends time-sorted events; appends every frame that became ready to `out` and
  /// returns how many.
  std::size_t push(std::span<const Event> events, std::vector<Frame>& out);
  /// @brief Declares that no event with t < now will follow; emits the frames at T <= now.
  std::size_t flush(Microseconds now, std::vector<Frame>& out);
  /// @brief Renders a frame at `t` from the buffered events now, whether or not the stream is
  /// complete before t (no effect on the schedule).
  Frame render(Microseconds t) const;
  /// @brief Forgets events, requests and the fixed-rate schedule.
  void reset();
  /// @brief Allocates and touches room for `events` buffered events, so a live stream does not
  /// stall on first-touch page faults while the buffer grows (call before streaming starts).
  void prefault(std::size_t events);
  /// @brief Number of requested frames not yet emitted.
  std::size_t pending_requests() const noexcept { return requests_.size(); }
  /// @brief The configuration in use.
  const Params& params() const noexcept { return params_; }

 private:
  std::size_t emit_ready(std::vector<Frame>& out);
  void trim();
  std::span<const Event> buffered() const noexcept;
  Microseconds first_tick_after(Microseconds t) const;

  Params params_;
  std::vector<Event> buffer_;  // time-sorted, live part starts at head_
  std::size_t head_ = 0;
  std::vector<Microseconds> requests_;  // sorted
  bool started_ = false;                // a first event has fixed the tick schedule
  Microseconds next_tick_{0};
  Microseconds horizon_{0};  // every event with t < horizon_ has been pushed
  bool have_horizon_ = false;
  bool discarded_any_ = false;
  Microseconds last_discarded_{0};  // time of the newest discarded event
};

}  // namespace evfuse::events
