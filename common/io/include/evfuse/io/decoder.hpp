#pragma once
/// @file
/// @brief Streaming decoders for event files: byte chunks in (split anywhere, even mid-word),
/// CD events and trigger edges appended to caller-owned vectors out. This header holds the
/// common interface and make_decoder(); each format's decoder has its own header
/// (evt2_decoder.hpp, evt21_decoder.hpp, evt3_decoder.hpp, dat_decoder.hpp, text_decoder.hpp).
///
/// Conventions shared by every decoder:
/// - Output is appended; the caller clears and reuses its vectors (no per-event allocation).
/// - Unknown or corrupt words are counted in DecodeStats::errors and skipped, never fatal.
/// - Events outside the sensor geometry are counted as errors (and out_of_bounds) and dropped.
///   A geometry of {0,0} means unknown: only the format's own field widths bound x and y.
/// - Time is extended to 64 bits: a backward step of the format's time-high counter by more than
///   half its range is a wrap (+range); smaller backward steps are taken as given.
/// - RAW decoders (EVT 2.0/2.1/3.0) drop words until the first TIME_HIGH (a stream may start
///   mid-way through a camera's output); those are counted in skipped_words, not errors.
/// - finish() marks the end of the stream: a trailing partial word counts as one error.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "evfuse/core/event.hpp"
#include "evfuse/io/format.hpp"

namespace evfuse::io {

/// @brief Counters of one decoder since construction or reset().
struct DecodeStats {
  std::uint64_t bytes = 0;          ///< Payload bytes fed to decode().
  std::uint64_t events = 0;         ///< CD events appended.
  std::uint64_t triggers = 0;       ///< Trigger edges appended.
  std::uint64_t errors = 0;         ///< Unknown/corrupt words, out-of-bounds events, partial tail.
  std::uint64_t out_of_bounds = 0;  ///< Events dropped for x/y outside the geometry (in errors).
  std::uint64_t skipped_words = 0;  ///< Words before the first TIME_HIGH (not errors); text:
                                    ///< a leading column-header line.
  std::uint64_t time_wraps = 0;     ///< Time-high wrap-arounds detected.

  friend bool operator==(const DecodeStats&, const DecodeStats&) = default;
};

/// @brief Common interface of the format decoders (one virtual call per chunk, none per event).
class Decoder {
 public:
  virtual ~Decoder() = default;
  Decoder(const Decoder&) = delete;
  Decoder& operator=(const Decoder&) = delete;

  /// @brief Decodes one chunk of payload bytes, appending to `events` and `triggers`.
  virtual void decode(std::span<const std::uint8_t> chunk, std::vector<Event>& events,
                      std::vector<TriggerEvent>& triggers) = 0;
  /// @brief Ends the stream: a buffered partial word (truncated input) counts as one error; the
  /// text decoder emits a last line that lacks its '\n'. The decoder may then be reset().
  virtual void finish(std::vector<Event>& events, std::vector<TriggerEvent>& triggers) = 0;
  /// @brief Forgets all state and statistics (e.g. before replaying a file from its start).
  virtual void reset() = 0;

  /// @brief The format this decoder reads.
  virtual Format format() const noexcept = 0;
  /// @brief Counters so far.
  const DecodeStats& stats() const noexcept { return stats_; }
  /// @brief The geometry events are checked against ({0,0}: unknown).
  SensorSize geometry() const noexcept { return geometry_; }

 protected:
  explicit Decoder(SensorSize geometry) noexcept : geometry_(geometry) {}
  DecodeStats stats_;
  SensorSize geometry_;
};

/// @brief Fixed-size little-endian word framing across chunks (at most W-1 carried bytes).
template <std::size_t W>
struct WordCarry {
  std::array<std::uint8_t, W> bytes{};
  std::size_t size = 0;
};

/// @brief A decoder for `format` (nullptr for kUnknown): one of the per-format decoders.
std::unique_ptr<Decoder> make_decoder(Format format, SensorSize geometry = {});

}  // namespace evfuse::io
