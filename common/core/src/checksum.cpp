#include "evfuse/core/checksum.hpp"

#include <cstring>

namespace evfuse {

namespace {
constexpr std::uint64_t kPrime1 = 0x9E3779B185EBCA87ULL;
constexpr std::uint64_t kPrime2 = 0xC2B2AE3D27D4EB4FULL;

constexpr std::uint64_t rotl(std::uint64_t v, int r) { return (v << r) | (v >> (64 - r)); }
constexpr std::uint64_t mix(std::uint64_t h, std::uint64_t w) {
  return rotl(h ^ (w * kPrime2), 31) * kPrime1;
}
}  // namespace

std::uint64_t checksum64(std::span<const std::uint8_t> bytes) noexcept {
  std::uint64_t lanes[4] = {kPrime1, kPrime2, ~kPrime1, ~kPrime2};
  const std::size_t n = bytes.size();
  std::size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    for (std::size_t k = 0; k < 4; ++k) {
      std::uint64_t w;
      std::memcpy(&w, bytes.data() + i + 8 * k, 8);
      lanes[k] = mix(lanes[k], w);
    }
  }
  std::uint64_t h = static_cast<std::uint64_t>(n) * kPrime1;
  for (std::uint64_t lane : lanes) h = mix(h, lane);
  for (; i < n; ++i) h = mix(h, bytes[i]);
  return h ^ (h >> 29);
}

}  // namespace evfuse
