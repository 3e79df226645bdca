#pragma once
/// @file
/// @brief A small MCAP (https://mcap.dev/spec, version 0) writer and reader: schemas, channels
/// and messages in chunks (zstd or uncompressed) with message indexes, a summary section
/// (schemas, channels, statistics, chunk indexes), summary offsets and a footer, so that other
/// tools can seek. The reader also reads files cut off mid-write (SIGKILL, power loss): every
/// message of every complete chunk is returned and the file is reported as truncated; recover()
/// rewrites such a file into a complete one. Pure C++ (libzstd, no DDS).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "evfuse/core/result.hpp"
#include "evfuse/core/time.hpp"

namespace evfuse::io::mcap {

/// @brief Chunk compression ("" or "zstd" in the file).
enum class Compression { kNone, kZstd };

/// @brief The name MCAP uses for a compression ("" for none).
std::string compression_name(Compression compression);

/// @brief Parses "none" or "zstd"; the error names the value and what is accepted.
Result<Compression> parse_compression(const std::string& name);

/// @brief A schema record: `name` is the type name, `encoding` e.g. "omgidl", `data` its text.
struct Schema {
  std::uint16_t id = 0;
  std::string name;
  std::string encoding;
  std::string data;
};

/// @brief A channel record: one topic with one schema and message encoding (e.g. "cdr").
struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;
  std::map<std::string, std::string> metadata;
};

/// @brief What the writer does.
struct WriterOptions {
  Compression compression = Compression::kZstd;
  int zstd_level = 1;                 ///< libzstd level (negative = faster, 1..19 = smaller)
  std::size_t chunk_size = 4u << 20;  ///< uncompressed bytes after which a chunk is closed
  std::string profile;                ///< header profile ("" = none)
  std::string library = "evfuse";     ///< header library string
  bool chunk_crc = true;              ///< CRC32 of each chunk's records (written as 0 when off)
  /// With zstd: a chunk whose first 64 KiB compress to more than 90 % (camera images, noise) is
  /// stored uncompressed (compression "" in its record), saving the time of compressing it.
  bool store_incompressible = true;
  bool sync_chunks = false;  ///< fdatasync after every chunk (power-loss safety, slower)
};

/// @brief One message to write. `zero_padding` zero bytes are appended after `data` in the
/// record (for fixed-size arrays whose unused tail is zero, without materialising it).
struct MessageView {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  Timestamp log_time{};
  Timestamp publish_time{};
  std::span<const std::byte> data;
  std::size_t zero_padding = 0;
};

/// @brief Counters of a writer.
struct WriterStats {
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;
  std::uint64_t uncompressed_bytes = 0;  ///< message record bytes before compression
  std::uint64_t file_bytes = 0;          ///< bytes written to the file so far
};

/// @brief Writes one MCAP file. Every chunk is written whole (records, then its message
/// indexes) and flushed to the operating system before the next one starts, so a process
/// killed at any instant leaves a file readable up to its last complete chunk. Not
/// thread-safe: one thread writes.
class Writer {
 public:
  /// @brief Creates (truncates) `path` and writes the magic and the header record.
  static Result<std::unique_ptr<Writer>> open(const std::filesystem::path& path,
                                              const WriterOptions& options);
  ~Writer();  ///< closes the file if close() was not called (errors are lost then)
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// @brief Adds a schema; returns its id (1, 2, ...).
  Result<std::uint16_t> add_schema(const std::string& name, const std::string& encoding,
                                   const std::string& data);
  /// @brief Adds a channel on a known schema id (0 = none); returns its id (0, 1, ...).
  Result<std::uint16_t> add_channel(std::uint16_t schema_id, const std::string& topic,
                                    const std::string& message_encoding,
                                    const std::map<std::string, std::string>& metadata = {});
  /// @brief Appends a message to the open chunk (closing it first when it is full). Fails on an
  /// unknown channel id or an I/O error (the error names the file).
  Status write(const MessageView& message);
  /// @brief Closes the open chunk now (no-op when empty).
  Status flush();
  /// @brief Writes the last chunk, the data end, the summary, summary offsets, the footer and
  /// the closing magic, then closes the file. Idempotent.
  Status close();

  const WriterStats& stats() const { return stats_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  struct Impl;
  explicit Writer(std::unique_ptr<Impl> impl, std::filesystem::path path);
  std::unique_ptr<Impl> impl_;
  std::filesystem::path path_;
  WriterStats stats_;
};

/// @brief Per-channel statistics of a file.
struct ChannelInfo {
  Channel channel;
  std::uint64_t messages = 0;
  std::optional<Timestamp> first_log_time;
  std::optional<Timestamp> last_log_time;
};

/// @brief What `evfuse mcap info` prints.
struct FileInfo {
  std::string profile;
  std::string library;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, ChannelInfo> channels;
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;
  std::optional<Timestamp> start;        ///< earliest message log time
  std::optional<Timestamp> end;          ///< latest message log time
  std::set<std::string> compressions;    ///< of the chunks ("" = none)
  std::uint64_t compressed_bytes = 0;    ///< chunk payload bytes in the file
  std::uint64_t uncompressed_bytes = 0;  ///< chunk payload bytes once decompressed
  bool has_summary = false;              ///< read from the summary section (else by scanning)
  bool truncated = false;                ///< the file ends before its footer (cut off mid-write)
  std::uint64_t skipped_bytes = 0;       ///< trailing bytes that form no complete record/chunk
  std::uint64_t file_bytes = 0;
};

/// @brief One message handed to a read callback; `data` is valid during the call only.
struct MessageRecord {
  const Channel* channel = nullptr;
  const Schema* schema = nullptr;  ///< nullptr when the channel has no schema
  std::uint32_t sequence = 0;
  Timestamp log_time{};
  Timestamp publish_time{};
  std::span<const std::byte> data;
};

/// @brief Which messages to read.
struct ReadOptions {
  std::set<std::string> topics;    ///< empty = all
  std::optional<Timestamp> start;  ///< log_time >= start
  std::optional<Timestamp> end;    ///< log_time < end
};

/// @brief What one read() delivered.
struct ReadStats {
  std::uint64_t messages = 0;        ///< delivered to the callback
  std::uint64_t corrupt_chunks = 0;  ///< skipped: failed to decompress or CRC mismatch
};

/// @brief Return false to stop reading.
using MessageCallback = std::function<bool(const MessageRecord&)>;

/// @brief Reads an MCAP file written by any conforming writer (chunked or not, zstd or
/// uncompressed; lz4 chunks are reported as an error naming the chunk offset).
class Reader {
 public:
  /// @brief Opens the file and reads its summary, or scans it when the summary is missing or
  /// the file is truncated. The error names the file and what is wrong (bad magic, ...).
  static Result<Reader> open(const std::filesystem::path& path);

  const FileInfo& info() const { return info_; }

  /// @brief Calls `on_message` for every selected message in file order (which is log-time
  /// order for files evfuse writes), chunk CRCs checked. Messages of a chunk that fails to
  /// decompress or has a CRC mismatch are skipped and counted. The error is for I/O failures.
  /// With a summary, chunks outside the time range or without a selected channel are skipped
  /// unread (chunk indexes).
  Result<ReadStats> read(const ReadOptions& options, const MessageCallback& on_message) const;

 private:
  Reader() = default;
  /// What the summary says about one chunk, to skip it unread.
  struct IndexedChunk {
    std::uint64_t start_time = 0;
    std::uint64_t end_time = 0;
    std::vector<std::uint16_t> channels;  ///< empty = not indexed
  };
  std::filesystem::path path_;
  FileInfo info_;
  std::uint64_t data_begin_ = 0;  ///< first record after the header
  std::uint64_t data_limit_ = 0;  ///< read() stops here (or at the data end record)
  std::map<std::uint64_t, IndexedChunk> chunk_index_;  ///< by chunk offset (with a summary)
};

/// @brief What recover() did.
struct RecoverReport {
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;
  bool input_truncated = false;
  std::uint64_t skipped_bytes = 0;
};

/// @brief Rewrites `in` (possibly truncated) into a complete, indexed file `out` with every
/// readable message.
Result<RecoverReport> recover(const std::filesystem::path& in, const std::filesystem::path& out,
                              const WriterOptions& options);

}  // namespace evfuse::io::mcap
