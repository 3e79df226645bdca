#pragma once
/// @file
/// @brief Shared by `evfuse calibrate` and `evfuse bench calibrate`: loading the inputs, running
/// the pipeline, evaluating against ground truth.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "evfuse/calib/config.hpp"
#include "evfuse/core/event.hpp"
#include "evfuse/core/result.hpp"

namespace evfuse::cli {

/// @brief The inputs and overrides of one calibration run.
struct CalibrateInputs {
  std::string rgb;
  double rgb_fps = 0;
  std::string rgb_timestamps;
  std::string events;
  std::string config;
  std::string model;     ///< "" = config.
  std::string mode;      ///< "" | clusters | single-object.
  std::string clusters;  ///< "" | S1 | S2.
  int frames = 0;        ///< Most RGB frames read (0 = all).
  int max_pairs = -1;    ///< -1 = config.
  std::string refine;    ///< "" | on | off.
  bool quiet = false;
};

/// @brief What a run produced.
struct CalibrateRun {
  calib::CalibrationResult result;
  cv::Size event_size;
  cv::Size rgb_size;
  std::size_t events = 0;
  double seconds_read_events = 0;
  double seconds_total = 0;
};

/// @brief The default configuration file (installed copy, else the source tree's).
std::filesystem::path default_calibration_config();
/// @brief Loads the config and applies the overrides; errors name the file, key or option.
Result<calib::CalibrationParams> load_calibration_params(const CalibrateInputs& in);
/// @brief Reads every event of `path`, time-sorted, and the sensor size.
Result<std::vector<Event>> read_all_events(const std::filesystem::path& path, SensorSize& size);
/// @brief Reads inputs and runs the pipeline.
Result<CalibrateRun> run_calibration(const CalibrateInputs& in,
                                     const calib::CalibrationParams& params);
/// @brief Error of `estimate` against a GT file (transform or points), as JSON.
Result<nlohmann::json> evaluate_against(const std::filesystem::path& gt,
                                        const calib::Mat3& estimate, cv::Size event_size);

}  // namespace evfuse::cli
