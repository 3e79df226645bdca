#pragma once
/// @file
/// @brief Fast 64-bit content checksum for end-to-end verification of large samples (frames).

#include <cstddef>
#include <cstdint>
#include <span>

namespace evfuse {

/// @brief Order-sensitive 64-bit checksum of `bytes` (8 bytes per step, ~10 GB/s). Not
/// cryptographic: detects torn, overwritten or misrouted buffers.
std::uint64_t checksum64(std::span<const std::uint8_t> bytes) noexcept;

}  // namespace evfuse
