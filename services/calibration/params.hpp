#pragma once
/// @file
/// @brief calibration service configuration (deploy/config/calibration.yaml; the
/// algorithm's `calibration:` map is read from the file named by `algorithm.config`).

#include <cstdint>
#include <filesystem>
#include <string>

#include "evfuse/calib/pipeline.hpp"
#include "evfuse/config/common_params.hpp"
#include "evfuse/core/time.hpp"

namespace evfuse::calibration {

/// @brief When calibrations run.
enum class Mode : std::uint8_t {
  kOnce,      ///< From the first full window, then monitor only.
  kPeriodic,  ///< Every period.
  kOnDemand,  ///< On SIGUSR1 (StopSignal user requests).
};

/// @brief `input:`.
struct InputParams {
  std::string rgb_topic;
  std::string events_topic;
  Nanoseconds rgb_time_offset{0};  ///< Added to RGB stamps before mapping to sensor time.
};

/// @brief `schedule:`.
struct ScheduleParams {
  Mode mode = Mode::kOnce;
  Nanoseconds window{0};  ///< Span of data per calibration.
  double max_fps = 0;     ///< RGB frames kept per second at most.
  Nanoseconds period{0};  ///< Periodic mode: start to start.
};

/// @brief `monitor:` (drift of the published transform).
struct MonitorParams {
  bool enabled = true;
  Nanoseconds period{0};    ///< Between checks.
  int frames = 0;           ///< RGB frames averaged per check.
  double tolerance_px = 0;  ///< RGB px: an event edge point this close to an RGB edge is aligned.
  double drift_ratio = 0;   ///< Failed check: score < drift_ratio * baseline.
  int confirm = 0;          ///< Consecutive failed checks before drift is reported.
  bool recalibrate_on_drift = true;
};

/// @brief `output:`.
struct OutputParams {
  std::string topic;
  std::uint32_t sensor_id = 0;
  std::filesystem::path result_path;  ///< Empty = off; else each published result (YAML).
};

/// @brief The whole file.
struct Params {
  config::ServiceSection service;
  config::DdsSection dds;
  std::filesystem::path algorithm_file;  ///< Holds the `calibration:` map.
  calib::CalibrationParams algorithm;
  InputParams input;
  ScheduleParams schedule;
  double max_error_px = 0;  ///< acceptance.max_error_px
  MonitorParams monitor;
  OutputParams output;

  /// @brief Reads the file and the algorithm file (whose errors name that file and line).
  static Params from_yaml(const config::Node& root);
  /// @brief Ranges of every key.
  config::Issues validate() const;
};

/// @brief "once", "periodic", "on_demand".
std::string_view to_string(Mode m);

}  // namespace evfuse::calibration
