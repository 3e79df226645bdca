#pragma once
// EVT 3.0 word layout shared by evt3_decoder.cpp and evt3_encoder.cpp (not installed): 16-bit
// little-endian words, the word type in bits 15..12. Types: 0x0 EVT_ADDR_Y, 0x2 EVT_ADDR_X,
// 0x3 VECT_BASE_X, 0x4 VECT_12, 0x5 VECT_8, 0x6 EVT_TIME_LOW, 0x7 CONTINUED_4, 0x8 EVT_TIME_HIGH,
// 0xA EXT_TRIGGER, 0xE OTHERS, 0xF CONTINUED_12; the others are reserved (decoded as errors).

#include <cstdint>

namespace evfuse::io::detail::evt3 {

/// Word types (the value of bits 15..12).
enum Type : std::uint16_t {
  kAddrY = 0x0,
  kAddrX = 0x2,
  kVectBaseX = 0x3,
  kVect12 = 0x4,
  kVect8 = 0x5,
  kTimeLow = 0x6,
  kContinued4 = 0x7,
  kTimeHigh = 0x8,
  kExtTrigger = 0xA,
  kOthers = 0xE,
  kContinued12 = 0xF,
};

/// Position of the type field.
constexpr unsigned kTypeShift = 12;

/// The type field of a word of type `t` (OR the payload into it).
constexpr std::uint16_t type_bits(Type t) noexcept {
  return static_cast<std::uint16_t>(t << kTypeShift);
}

}  // namespace evfuse::io::detail::evt3
