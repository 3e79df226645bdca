#pragma once
/// @file
/// @brief Streaming decoder of Prophesee RAW EVT 2.0.
///
/// Conventions and the common interface: evfuse/io/decoder.hpp.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "evfuse/core/event.hpp"
#include "evfuse/io/decoder.hpp"

namespace evfuse::io {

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

}  // namespace evfuse::io
