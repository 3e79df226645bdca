#pragma once
/// @file
/// @brief Streaming decoder of Prophesee RAW EVT 2.1.
///
/// Conventions and the common interface: evfuse/io/decoder.hpp.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "evfuse/core/event.hpp"
#include "evfuse/io/decoder.hpp"

namespace evfuse::io {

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

}  // namespace evfuse::io
