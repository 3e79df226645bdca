#pragma once
/// @file
/// @brief EVT 3.0 encoder: CD events and trigger edges to Prophesee RAW EVT 3.0 bytes, using
/// vector words (VECT_BASE_X + VECT_12/VECT_8) for runs of same-row, same-polarity, same-time
/// events, so that Evt3Decoder gives back exactly the input.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "evfuse/core/event.hpp"

namespace evfuse::io {

/// @brief Counters of an Evt3Encoder.
struct Evt3EncodeStats {
  std::uint64_t words = 0;         ///< 16-bit words written.
  std::uint64_t vector_words = 0;  ///< VECT_12 + VECT_8 words.
  std::uint64_t single_words = 0;  ///< EVT_ADDR_X words.
  std::uint64_t dropped = 0;       ///< Inputs not representable (x/y >= 2048, channel >= 16,
                                   ///< t < 0, or a backward time step of more than ~8.4 s).
};

/// @brief Stateful EVT 3.0 encoder; successive encode() calls continue one stream.
///
/// Input events should be in non-decreasing time order (as cameras produce them); backward steps
/// of up to 2047 * 4096 us are encoded exactly, larger ones are dropped. Time starts at 0: the
/// first TIME_HIGH words count up from 0 so that a 64-bit time beyond the 24-bit range (and every
/// wrap) decodes exactly. Within a call, triggers are interleaved with events by time (a trigger
/// goes before events of the same time).
class Evt3Encoder {
 public:
  /// @brief Appends the words for `events` and `triggers` to `out` (little-endian bytes).
  void encode(std::span<const Event> events, std::span<const TriggerEvent> triggers,
              std::vector<std::uint8_t>& out);
  /// @brief Forgets the stream state (the next call starts a new stream).
  void reset() noexcept;
  /// @brief Counters so far.
  const Evt3EncodeStats& stats() const noexcept { return stats_; }

 private:
  void put(std::uint16_t word, std::vector<std::uint8_t>& out);
  bool set_time(std::int64_t t, std::vector<std::uint8_t>& out);
  void put_y(std::uint16_t y, std::vector<std::uint8_t>& out);
  std::size_t put_run(std::span<const Event> events, std::size_t first,
                      std::vector<std::uint8_t>& out);

  Evt3EncodeStats stats_;
  std::int64_t time_high_ = 0;  ///< Extended TIME_HIGH the decoder holds.
  std::uint16_t time_low_ = 0;
  std::uint16_t y_ = 0;
  bool started_ = false;
  bool low_valid_ = false;
  bool y_valid_ = false;
};

/// @brief RAW header for an EVT 3.0 stream: `% evt 3.0`, `% format EVT3;height=H;width=W`,
/// `% geometry WxH`, then each extra `% key value`, then `% end`.
std::string make_evt3_header(SensorSize geometry,
                             std::span<const std::pair<std::string, std::string>> extra = {});

/// @brief Convenience: header plus the whole encoded stream.
std::vector<std::uint8_t> encode_evt3_file(SensorSize geometry, std::span<const Event> events,
                                           std::span<const TriggerEvent> triggers = {});

}  // namespace evfuse::io
