#pragma once
/// @file
/// @brief `evfuse listen`: the traffic-control-center consumer. Subscribes over UDP (a
/// participant profile without shared memory, as on another host) to fused objects, detections,
/// calibration and health, prints each sample as one JSON line and/or collects fused objects
/// into an OpenLABEL file, and measures per topic the rate and the latency from the capture stamp
/// to arrival.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "evfuse/core/result.hpp"
#include "evfuse/core/time.hpp"

namespace evfuse::playback {

/// @brief What to listen to.
struct ListenOptions {
  std::filesystem::path profiles;
  std::string participant_profile = "evfuse_udp_loopback";
  int domain = 0;
  std::vector<std::string> topics;  ///< TOPIC or TOPIC:TYPE; empty = objects + health
  bool json_lines = false;          ///< print every sample as a JSON line
  std::filesystem::path openlabel;  ///< "" = off; fused objects / detections as OpenLABEL
  std::filesystem::path class_map;  ///< "" = the TUMTraf classes
  Nanoseconds duration{0};          ///< 0 = until stopped
  std::uint64_t count = 0;          ///< > 0: stop after this many samples (all topics)
};

/// @brief Per-topic figures.
struct TopicListenStats {
  std::string topic;
  std::string type;
  std::uint64_t received = 0;
  double rate_hz = 0;
  double latency_p50_ms = 0;
  double latency_p99_ms = 0;
  double latency_max_ms = 0;
};

/// @brief What a listen saw.
struct ListenReport {
  std::vector<TopicListenStats> topics;
  std::uint64_t received = 0;
  std::uint64_t openlabel_frames = 0;
  double seconds = 0;
};

/// @brief Listens until `stop()`, the duration or the count; JSON lines go to `lines`; a status
/// line per second goes to `status` (when non-null). The error names the topic or file.
Result<ListenReport> listen(const ListenOptions& options, const std::function<bool()>& stop,
                            std::ostream& lines, std::ostream* status);

}  // namespace evfuse::playback
