#pragma once
/// @file
/// @brief Replays an MCAP recording of evfuse topics into DDS: every message is decoded with its
/// channel's evfuse type (by schema name) and published on its topic (or a remapped one) at its
/// recorded log time, scaled by a rate, so services run on recorded data as on live data.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "evfuse/core/result.hpp"
#include "evfuse/core/time.hpp"

namespace evfuse::playback {

/// @brief What to replay and how.
struct ReplayOptions {
  std::filesystem::path file;
  std::filesystem::path profiles;  ///< Fast DDS XML profiles
  std::string participant_profile = "evfuse_local";
  int domain = 0;
  double rate = 1.0;                         ///< > 0: speed factor; 0: as fast as possible
  bool loop = false;                         ///< start over at the end (until stopped)
  std::set<std::string> topics;              ///< recorded topic names; empty = all
  Nanoseconds start{0};                      ///< skip this much of the recording's start
  std::optional<Nanoseconds> duration;       ///< replay at most this much recorded time
  std::map<std::string, std::string> remap;  ///< recorded topic -> published topic
  Nanoseconds wait_for_subscribers{0};       ///< wait up to this long for a reader on every topic
  /// Spin (yielding) this long before each due time instead of sleeping to it: a timed sleep
  /// wakes up late by up to a few ms; 0 sleeps only (no busy core between messages).
  Nanoseconds spin = std::chrono::milliseconds(2);
  /// SCHED_FIFO priority (1..99) of the thread that sends on schedule; 0: normal scheduling.
  int realtime_priority = 0;
};

/// @brief Counters of one published topic.
struct TopicReplayStats {
  std::string recorded_topic;
  std::string topic;
  std::string type;
  std::uint64_t published = 0;
  std::uint64_t failed = 0;  ///< decode errors, failed loans and writes
};

/// @brief What a replay did.
struct ReplayStats {
  std::map<std::string, TopicReplayStats> topics;  ///< by recorded topic
  std::uint64_t published = 0;
  std::uint64_t failed = 0;
  std::uint64_t skipped_channels = 0;  ///< channels without an evfuse schema (not replayed)
  std::uint64_t corrupt_chunks = 0;
  std::uint64_t loops = 0;  ///< completed passes
  double wall_s = 0;
  double recorded_s = 0;       ///< span of the selected part of the recording
  double max_lateness_ms = 0;  ///< worst publish time behind schedule
  double lateness_p50_ms = 0;  ///< median publish time behind schedule
  double lateness_p95_ms = 0;
  bool realtime = false;       ///< the dispatcher ran at SCHED_FIFO
  std::string realtime_error;  ///< why SCHED_FIFO was refused, when it was asked for
  bool stopped = false;        ///< ended by the stop flag, not by the end of the recording
};

/// @brief Progress: recorded seconds done, of the total (per pass), and messages so far.
using ReplayProgress = std::function<void(double done_s, double total_s, std::uint64_t messages)>;

/// @brief Replays until the end (or forever with loop) or until `stop()` is true. The error
/// names the file or the topic that could not be set up.
Result<ReplayStats> replay(const ReplayOptions& options, const std::function<bool()>& stop,
                           const ReplayProgress& progress);

}  // namespace evfuse::playback
