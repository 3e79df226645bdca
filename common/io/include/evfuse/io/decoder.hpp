#pragma once
/// @file
/// @brief Streaming decoders for event files: byte chunks in (split anywhere, even mid-word),
/// CD events and trigger edges appended to caller-owned vectors out.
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
#include <string>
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

/// @brief Prophesee EVT 2.0 (32-bit words: CD_OFF, CD_ON, EVT_TIME_HIGH, EXT_TRIGGER, OTHERS,
/// CONTINUED). Time = TIME_HIGH (28 bits) << 6 | 6-bit LSB, wrapping every 2^34 us.
class Evt2Decoder final : public Decoder {
 public:
  explicit Evt2Decoder(SensorSize geometry = {}) noexcept : Decoder(geometry) {}
  void decode(std::span<const std::uint8_t> chunk, std::vector<Event>& events,
              std::vector<TriggerEvent>& triggers) override;
  void finish(std::vector<Event>& events, std::vector<TriggerEvent>& triggers) override;
  void reset() override;
  Format format() const noexcept override { return Format::kEvt2; }

 private:
  void decode_words(const std::uint8_t* p, std::size_t n, std::vector<Event>& events,
                    std::vector<TriggerEvent>& triggers);
  WordCarry<4> carry_;
  std::int64_t time_high_ = 0;  ///< Extended TIME_HIGH (28-bit field plus wraps).
  bool synced_ = false;
};

/// @brief Prophesee EVT 2.1 (64-bit words, stored as one little-endian u64: bits 63..60 type,
/// 59..54 time LSB, 53..43 x base, 42..32 y, 31..0 valid mask for x base + i).
class Evt21Decoder final : public Decoder {
 public:
  explicit Evt21Decoder(SensorSize geometry = {}) noexcept : Decoder(geometry) {}
  void decode(std::span<const std::uint8_t> chunk, std::vector<Event>& events,
              std::vector<TriggerEvent>& triggers) override;
  void finish(std::vector<Event>& events, std::vector<TriggerEvent>& triggers) override;
  void reset() override;
  Format format() const noexcept override { return Format::kEvt21; }

 private:
  void decode_words(const std::uint8_t* p, std::size_t n, std::vector<Event>& events,
                    std::vector<TriggerEvent>& triggers);
  WordCarry<8> carry_;
  std::int64_t time_high_ = 0;
  bool synced_ = false;
};

/// @brief Prophesee EVT 3.0 (16-bit stateful words: ADDR_Y, ADDR_X, VECT_BASE_X, VECT_12,
/// VECT_8, TIME_LOW, TIME_HIGH, EXT_TRIGGER, CONTINUED_4/12, OTHERS). Time = TIME_HIGH << 12 |
/// TIME_LOW (24 bits), wrapping every 16.777216 s; TIME_LOW is taken as given.
class Evt3Decoder final : public Decoder {
 public:
  explicit Evt3Decoder(SensorSize geometry = {}) noexcept : Decoder(geometry) {}
  void decode(std::span<const std::uint8_t> chunk, std::vector<Event>& events,
              std::vector<TriggerEvent>& triggers) override;
  void finish(std::vector<Event>& events, std::vector<TriggerEvent>& triggers) override;
  void reset() override;
  Format format() const noexcept override { return Format::kEvt3; }

 private:
  void decode_words(const std::uint8_t* p, std::size_t n, std::vector<Event>& events,
                    std::vector<TriggerEvent>& triggers);
  WordCarry<2> carry_;
  std::vector<Event> stage_;    ///< Staging area for one block of words (allocated once).
  std::int64_t time_high_ = 0;  ///< Extended TIME_HIGH (12-bit field plus wraps).
  std::int64_t time_ = 0;       ///< time_high_ << 12 | time_low_.
  std::uint16_t time_low_ = 0;
  std::uint16_t y_ = 0;
  std::uint16_t base_x_ = 0;
  Polarity vect_polarity_ = Polarity::kOff;
  bool synced_ = false;
};

/// @brief Prophesee DAT Event2D payload (8-byte records: u32 t in us, u32 x bits 0..13, y bits
/// 14..27, polarity bit 28). The 32-bit time is extended across wraps like the RAW formats.
class DatDecoder final : public Decoder {
 public:
  explicit DatDecoder(SensorSize geometry = {}) noexcept : Decoder(geometry) {}
  void decode(std::span<const std::uint8_t> chunk, std::vector<Event>& events,
              std::vector<TriggerEvent>& triggers) override;
  void finish(std::vector<Event>& events, std::vector<TriggerEvent>& triggers) override;
  void reset() override;
  Format format() const noexcept override { return Format::kDat; }

 private:
  void decode_records(const std::uint8_t* p, std::size_t n, std::vector<Event>& events);
  WordCarry<8> carry_;
  std::int64_t wrap_base_ = 0;
  std::uint32_t last_t_ = 0;
  bool started_ = false;
};

/// @brief Text events: one `t x y p` per line (t in us, integers; separated by spaces, tabs or
/// commas; p is 0/1, or -1 for OFF). Empty lines and lines starting with '#' are ignored; a first
/// non-numeric line is taken as a column header (skipped_words); other malformed lines are errors.
class TextDecoder final : public Decoder {
 public:
  explicit TextDecoder(SensorSize geometry = {}) noexcept : Decoder(geometry) {}
  void decode(std::span<const std::uint8_t> chunk, std::vector<Event>& events,
              std::vector<TriggerEvent>& triggers) override;
  void finish(std::vector<Event>& events, std::vector<TriggerEvent>& triggers) override;
  void reset() override;
  Format format() const noexcept override { return Format::kText; }

  /// @brief Longest accepted line; longer lines are one error each.
  static constexpr std::size_t kMaxLine = 256;

 private:
  void decode_line(std::string_view line, std::vector<Event>& events);
  std::string line_;
  bool overlong_ = false;
  bool seen_data_ = false;
};

/// @brief A decoder for `format` (nullptr for kUnknown).
std::unique_ptr<Decoder> make_decoder(Format format, SensorSize geometry = {});

}  // namespace evfuse::io
