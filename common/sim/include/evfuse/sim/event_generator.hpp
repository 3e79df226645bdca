#pragma once
/// @file
/// @brief ESIM-style event generation from linear intensity images rendered at a high rate.
///
/// Each pixel keeps a reference log intensity. Between two samples the log intensity
/// L = log(I + log_eps) is interpolated linearly in time; every crossing of ref + C_on (ON) or
/// ref - C_off (OFF) emits an event at the interpolated crossing time and moves the reference
/// by one threshold. C_on and C_off vary per pixel (Gaussian, fixed at construction). An event
/// closer than `refractory` to the pixel's previous event is suppressed (the reference still
/// moves). Background noise (Poisson, uniform over the sensor) and hot pixels (a fixed set of
/// pixels firing at a high Poisson rate) are added. Output is sorted by (t, y, x).

#include <cstdint>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/config/issues.hpp"
#include "evfuse/core/event.hpp"
#include "evfuse/core/time.hpp"

namespace evfuse::sim {

/// @brief The event sensor model.
class EventGenerator {
 public:
  /// @brief Sensor settings.
  struct Params {
    SensorSize sensor{640, 480};
    double contrast_on = 0.2;      ///< Mean ON threshold (log units).
    double contrast_off = 0.2;     ///< Mean OFF threshold (log units).
    double contrast_sigma = 0.03;  ///< Per-pixel standard deviation of both thresholds.
    Microseconds refractory{200};
    double background_rate_hz = 0.05;  ///< Noise events per pixel per second.
    double hot_pixel_fraction = 5e-5;  ///< Share of pixels that are hot.
    double hot_pixel_rate_hz = 200;    ///< Events per second of each hot pixel.
    double log_eps = 0.001;            ///< L = log(I + log_eps), I in [0, 1] (1 = white by day).
    int max_events_per_step = 16;      ///< Per pixel and sample, a guard against jumps.

    /// @brief Sensor 1..2047 px (EVT 3.0), thresholds > 0.01, sigma in [0, C/3], refractory
    /// >= 0, rates >= 0, hot fraction in [0, 0.01], log_eps > 0.
    config::Issues validate() const;
  };

  /// @brief Draws the per-pixel thresholds and hot pixels from `seed`.
  EventGenerator(const Params& params, std::uint64_t seed);

  /// @brief Starts at the first sample (CV_32FC1 linear intensity, sensor-sized) at time t.
  /// Each reference starts a random fraction of a threshold below the sample (sensors start in
  /// arbitrary states), so that pixels are not synchronised.
  void reset(const cv::Mat& intensity, Microseconds t);
  /// @brief Next sample at t (> previous); appends the events with previous <= t_event < t.
  void process(const cv::Mat& intensity, Microseconds t, std::vector<Event>& out);

  /// @brief The settings in use.
  const Params& params() const noexcept { return params_; }

 private:
  void to_log(const cv::Mat& intensity, cv::Mat& log_out) const;
  void add_noise(Microseconds t0, Microseconds t1, std::vector<Event>& out);

  Params params_;
  std::mt19937_64 rng_;
  cv::Mat c_on_, c_off_;  // CV_32FC1 thresholds
  cv::Mat ref_, prev_, now_;
  std::vector<std::int64_t> last_t_;
  std::vector<std::uint32_t> hot_;  // pixel indices
  Microseconds t_prev_{0};
  bool started_ = false;
};

}  // namespace evfuse::sim
