#pragma once
/// @file
/// @brief Streaming decoder of the Prophesee DAT Event2D payload.
///
/// Conventions and the common interface: evfuse/io/decoder.hpp.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "evfuse/core/event.hpp"
#include "evfuse/io/decoder.hpp"

namespace evfuse::io {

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

}  // namespace evfuse::io
