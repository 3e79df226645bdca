#pragma once
/// @file
/// @brief event_frames configuration (deploy/config/event_frames.yaml).

#include <filesystem>
#include <optional>
#include <string>

#include "evfuse/config/common_params.hpp"
#include "evfuse/events/accumulator.hpp"
#include "evfuse/events/alignment.hpp"
#include "evfuse/events/filter_chain.hpp"

namespace evfuse::event_frames {

/// @brief `input:` topics.
struct InputParams {
  std::string events_topic;
  std::string rgb_topic;          ///< "" = fixed-rate frames; else frames at these image stamps
  std::string calibration_topic;  ///< "" = the static alignment.transform only
};

/// @brief `output:`.
struct OutputParams {
  std::string frame_topic;
  std::uint32_t sensor_id = 0;
  std::filesystem::path report_path;  ///< "" = off; else a JSON run report written at exit
};

/// @brief The whole file.
struct Params {
  config::ServiceSection service;
  config::DdsSection dds;
  InputParams input;
  SensorSize sensor{};
  events::FilterChainParams filters;
  events::Accumulator::Params accumulation;
  std::optional<events::EventAligner::Params> alignment;
  OutputParams output;

  static Params from_yaml(const config::Node& root);
  config::Issues validate() const;
};

}  // namespace evfuse::event_frames
