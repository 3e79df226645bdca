#pragma once
/// @file
/// @brief EventFileReader: opens an event file (RAW EVT 2.0/2.1/3.0, DAT, text), parses its
/// header and decodes it chunk by chunk; inspect(): whole-file summary figures.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <vector>

#include "evfuse/core/event.hpp"
#include "evfuse/core/result.hpp"
#include "evfuse/io/decoder.hpp"
#include "evfuse/io/format.hpp"
#include "evfuse/io/header.hpp"

namespace evfuse::io {

/// @brief Streams events from a file. Not copyable; movable.
class EventFileReader {
 public:
  /// @brief Largest header accepted (bytes).
  static constexpr std::size_t kMaxHeaderBytes = 1 << 20;

  EventFileReader() = default;
  EventFileReader(EventFileReader&&) noexcept = default;
  EventFileReader& operator=(EventFileReader&&) noexcept = default;

  /// @brief Opens `path` and parses its header. The format is `format` when given, else the one
  /// the header names, else the one the extension implies; fails when none does.
  Status open(const std::filesystem::path& path, std::optional<Format> format = std::nullopt);

  /// @brief Reads up to `max_bytes` (> 0) of payload and appends the decoded events and triggers.
  /// Returns the number of payload bytes consumed; 0 means end of file (the decoder has then been
  /// finished). Fails on a read error or when no file is open.
  Result<std::size_t> read_next(std::vector<Event>& events, std::vector<TriggerEvent>& triggers,
                                std::size_t max_bytes = 1 << 20);

  /// @brief Goes back to the first payload byte with a fresh decoder (for looping replay).
  Status rewind();

  bool is_open() const noexcept { return decoder_ != nullptr; }
  /// @brief True once read_next() has reached the end of the file.
  bool eof() const noexcept { return eof_; }
  Format format() const noexcept { return format_; }
  /// @brief Geometry from the header ({0,0} when unknown).
  SensorSize geometry() const noexcept { return header_.geometry; }
  const FileHeader& header() const noexcept { return header_; }
  /// @brief Decoder counters (empty before open()).
  const DecodeStats& stats() const noexcept;

 private:
  std::ifstream file_;
  FileHeader header_;
  std::unique_ptr<Decoder> decoder_;
  std::vector<std::uint8_t> buffer_;
  Format format_ = Format::kUnknown;
  bool eof_ = false;
};

/// @brief Whole-file figures (CD events unless stated).
struct InspectSummary {
  Format format = Format::kUnknown;
  std::uint16_t width = 0;   ///< 0 when the file does not say.
  std::uint16_t height = 0;  ///< 0 when the file does not say.
  std::uint64_t events = 0;
  std::uint64_t off = 0;
  std::uint64_t on = 0;
  std::int64_t t_min_us = 0;  ///< 0 when there are no events.
  std::int64_t t_max_us = 0;
  std::int64_t sum_t_us = 0;
  std::uint64_t sum_x = 0;
  std::uint64_t sum_y = 0;
  std::uint64_t triggers = 0;  ///< Trigger edges.
  std::uint64_t errors = 0;    ///< DecodeStats::errors.
};

/// @brief Decodes all of `path` and summarises it (see EventFileReader::open for `format`).
Result<InspectSummary> inspect(const std::filesystem::path& path,
                               std::optional<Format> format = std::nullopt);

}  // namespace evfuse::io
