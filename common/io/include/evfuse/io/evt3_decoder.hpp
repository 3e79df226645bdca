#pragma once
/// @file
/// @brief Streaming decoder of Prophesee RAW EVT 3.0.
///
/// Conventions and the common interface: evfuse/io/decoder.hpp.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "evfuse/core/event.hpp"
#include "evfuse/io/decoder.hpp"

namespace evfuse::io {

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

}  // namespace evfuse::io
