#pragma once
/// @file
/// @brief Transport benchmark: a publisher and a subscriber process exchange 1920x1200x3 frames
/// and 1 MiB event packets, over zero-copy data sharing and over UDP loopback, in the same run.
/// The subscriber verifies every sample's content (frame checksum, event pattern).

#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "evfuse/core/result.hpp"

namespace evfuse::dds::bench {

/// @brief One side of one benchmark case, run in its own process.
struct WorkerOptions {
  std::string role;       ///< "pub" or "sub"
  std::string transport;  ///< "zero_copy" (data sharing + loans) or "udp" (UDPv4 127.0.0.1)
  std::string stream;     ///< "frames" (6.9 MB images) or "events" (1 MiB packets)
  std::string topic;      ///< topic name (unique per run so parallel runs never mix)
  std::filesystem::path profiles;
  int domain = 0;
  int count = 500;              ///< samples to publish / expect
  double rate_hz = 50.0;        ///< publish rate
  double match_timeout_s = 15;  ///< how long to wait for the other side
  double idle_timeout_s = 3;    ///< subscriber: stop after this long without data
};

/// @brief Runs a worker; prints one JSON object on stdout. Returns the process exit code.
int run_worker(const WorkerOptions& options);

/// @brief The whole benchmark.
struct BenchOptions {
  std::filesystem::path profiles;
  std::string executable;  ///< program that understands `bench dds-worker` (normally evfuse)
  int domain = 0;
  int frames = 500;
  double frame_rate_hz = 50.0;
  int packets = 3000;
  double packet_rate_hz = 1000.0;
};

/// @brief Runs all cases as child processes and returns the combined report.
Result<nlohmann::json> run(const BenchOptions& options,
                           const std::function<void(const std::string&)>& progress);

}  // namespace evfuse::dds::bench
