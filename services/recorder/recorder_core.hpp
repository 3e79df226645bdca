#pragma once
/// @file
/// @brief The recorder's core (no DDS, no IDL types): samples already encoded as CDR go through a
/// bounded queue to a writer thread that appends them to MCAP files (common/io), starting a new
/// file past a size or a duration. A full queue drops the sample and counts it per channel;
/// nothing blocks the thread that receives from DDS.

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "evfuse/core/result.hpp"
#include "evfuse/core/time.hpp"
#include "evfuse/io/mcap.hpp"

namespace evfuse::recorder {

/// @brief Where and how recordings are written (`output:` of deploy/config/recorder.yaml).
struct OutputParams {
  std::filesystem::path path;     ///< FILE.mcap; see file_name()
  bool timestamped = false;       ///< insert _<UTC start YYYYmmddTHHMMSSZ> before .mcap
  std::uint64_t split_bytes = 0;  ///< > 0: a new file once a file has this many bytes
  Nanoseconds split_duration{0};  ///< > 0: a new file once a file spans this much log time
  io::mcap::WriterOptions writer;
  std::uint64_t queue_bytes = 512ull << 20;  ///< bytes of samples waiting for the writer at most
};

/// @brief The name of file number `index` (0, 1, ...) of a recording started at `start`:
/// `path` itself, with `_<UTC start>` when timestamped and, from the second file on,
/// `_<index, 3 digits>` before the extension (evfuse.mcap, evfuse_001.mcap, ...). The recorder
/// never overwrites a file: it takes the next free number.
std::filesystem::path file_name(const OutputParams& p, Timestamp start, std::size_t index);

/// @brief One channel: a topic and its schema.
struct ChannelSpec {
  std::string topic;
  std::string schema_name;
  std::string schema_encoding = "omgidl";
  std::string schema_text;
  std::string message_encoding = "cdr";
  std::map<std::string, std::string> metadata;
};

/// @brief One received sample: the CDR payload (`bytes`, from acquire()) followed by
/// `zero_tail` zero bytes.
struct Sample {
  std::size_t channel = 0;
  Timestamp log_time{};      ///< receive time
  Timestamp publish_time{};  ///< the sample's capture stamp
  std::uint32_t sequence = 0;
  std::vector<std::byte> bytes;
  std::size_t zero_tail = 0;
};

/// @brief Counters of one channel.
struct ChannelStats {
  std::string topic;
  std::uint64_t received = 0;        ///< handed to push()
  std::uint64_t written = 0;         ///< in a file
  std::uint64_t dropped_queue = 0;   ///< push() found the queue full
  std::uint64_t dropped_source = 0;  ///< lost before push(): overwritten loans, sequence gaps
  std::uint64_t dropped_write = 0;   ///< lost to a write error
  std::uint64_t bytes = 0;           ///< message payload bytes written (zero tails included)
};

/// @brief Counters of the whole recording.
struct RecorderStats {
  std::vector<ChannelStats> channels;
  std::vector<std::filesystem::path> files;
  std::uint64_t file_bytes = 0;     ///< bytes in all files
  std::uint64_t payload_bytes = 0;  ///< message payload bytes written
  std::uint64_t queue_peak_bytes = 0;
  std::uint64_t dropped = 0;  ///< all drops of all channels
  std::string write_error;    ///< the first write error, "" if none
};

/// @brief The writer side of a recording.
class RecorderCore {
 public:
  RecorderCore(OutputParams params, std::vector<ChannelSpec> channels);
  ~RecorderCore();
  RecorderCore(const RecorderCore&) = delete;
  RecorderCore& operator=(const RecorderCore&) = delete;

  /// @brief Creates the folder, opens the first file (the error names it) and starts the writer
  /// thread.
  Status start(Timestamp start_time);
  /// @brief An empty buffer for a sample (a recycled one when available).
  std::vector<std::byte> acquire();
  /// @brief Queues a sample; false (dropped and counted) when it would exceed the queue bound or
  /// the writer failed. Thread-safe.
  bool push(Sample&& sample);
  /// @brief Counts samples of `channel` lost before push() (thread-safe).
  void add_source_drops(std::size_t channel, std::uint64_t n);
  /// @brief Writes everything queued, closes the file and stops the thread. Idempotent.
  Status stop();

  /// @brief A consistent copy of the counters.
  RecorderStats stats() const;
  /// @brief True once a write failed (the disk is full...): later samples are dropped.
  bool failed() const;
  /// @brief Health detail: "files= MB= queue_MB= dropped <topic>=<n> ..." (<= 255 characters).
  std::string health_detail() const;

 private:
  void writer_loop();
  Status write_one(const Sample& s);
  Status open_file(std::size_t index);
  Status rotate_if_due(const Sample& s);
  void recycle(std::vector<std::byte>&& buffer);
  void keep_locked(std::vector<std::byte>&& buffer);  ///< into the free list, mutex_ held

  OutputParams p_;
  std::vector<ChannelSpec> specs_;
  Timestamp start_{};

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Sample> queue_;
  std::uint64_t queued_bytes_ = 0;
  std::vector<std::vector<std::byte>> free_;
  std::uint64_t free_bytes_ = 0;  ///< capacity held by free_
  bool stopping_ = false;
  RecorderStats stats_;

  // Writer thread only.
  std::unique_ptr<io::mcap::Writer> writer_;
  std::size_t file_index_ = 0;
  std::optional<Timestamp> file_first_log_;
  std::map<std::string, std::uint16_t> schema_ids_;  // in the current file
  std::vector<int> channel_ids_;                     // -1 = not yet in the current file
  std::uint64_t closed_files_bytes_ = 0;
  std::thread thread_;
  bool started_ = false;
};

}  // namespace evfuse::recorder
