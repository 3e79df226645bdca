#pragma once
/// @file
/// @brief event_driver configuration (deploy/config/event_driver.yaml).

#include <filesystem>
#include <optional>
#include <string>

#include "evfuse/config/common_params.hpp"
#include "evfuse/events/anti_flicker_filter.hpp"
#include "evfuse/events/time_guard.hpp"
#include "evfuse/io/format.hpp"

namespace evfuse::event_driver {

/// @brief `source:` — where events come from.
struct SourceParams {
  std::string kind;                  ///< "file" (live cameras need OpenEB, see README)
  std::filesystem::path path;        ///< recording to replay
  std::optional<io::Format> format;  ///< nullopt = "auto" (header, then extension)
  SensorSize geometry{};             ///< {0,0} = from the file header
  double speed = 1;                  ///< 1 = real time, 2 = twice as fast, 0 = as fast as possible
  bool loop = false;
  Timestamp start_at{};         ///< Recording time 0 is replayed at this common-clock time
                                ///< (epoch = off: the first event at once)
  std::size_t chunk_bytes = 0;  ///< bytes decoded per step
  std::uint32_t sensor_id = 0;
};

/// @brief `output:` — packets and topics.
struct OutputParams {
  Microseconds packet_duration{};  ///< sensor time per packet (`packet_duration_s`)
  std::size_t max_events = 0;      ///< per packet, <= 65536
  std::string events_topic;
  std::string triggers_topic;
  Nanoseconds wait_for_subscribers{};   ///< before replay starts (`wait_for_subscribers_s`)
  Nanoseconds match_settle{};           ///< after the first match, for the reader to match back
                                        ///< (`match_settle_s`)
  Nanoseconds recreate_writer_after{};  ///< of failed loans before the events writer is replaced
                                        ///< (`recreate_writer_after_s`; 0 = never)
};

/// @brief The whole file.
struct Params {
  config::ServiceSection service;
  config::DdsSection dds;
  SourceParams source;
  OutputParams output;
  events::TimeGuard::Params time_guard;
  std::optional<events::AntiFlickerFilter::Params> anti_flicker;

  static Params from_yaml(const config::Node& root);
  config::Issues validate() const;
  /// @brief What --check-config checks beyond validate(): the recording opens, is a regular file
  /// and of a known format, and the sensor geometry is known (header or `source.width/height`).
  config::Issues preflight() const;
};

}  // namespace evfuse::event_driver
