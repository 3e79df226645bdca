#pragma once
// Helpers shared by the evfuse_io tests.

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "evfuse/core/event.hpp"
#include "evfuse/io/decoder.hpp"

namespace evfuse::io::test {

/// Folder of the real recordings; tests skip when it is absent.
inline std::filesystem::path events_dir() {
  return std::filesystem::path(EVFUSE_SHARED_DATA_DIR) / "events";
}

#define EVFUSE_REQUIRE_FILE(path)                                                  \
  do {                                                                             \
    if (!std::filesystem::exists(path)) {                                          \
      GTEST_SKIP() << "test data not found: " << (path).string()                   \
                   << " (shared data folder missing; set EVFUSE_SHARED_DATA_DIR)"; \
    }                                                                              \
  } while (0)

inline std::vector<std::uint8_t> read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Everything one decode produced.
struct Decoded {
  std::vector<Event> events;
  std::vector<TriggerEvent> triggers;
  DecodeStats stats;
};

/// Decodes `bytes` in chunks whose sizes come from `next_size` (0 = all at once), then finish().
template <class NextSize>
Decoded decode_chunked(Decoder& decoder, std::span<const std::uint8_t> bytes, NextSize next_size) {
  Decoded out;
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    std::size_t n = next_size();
    if (n == 0 || n > bytes.size() - pos) n = bytes.size() - pos;
    decoder.decode(bytes.subspan(pos, n), out.events, out.triggers);
    pos += n;
  }
  decoder.finish(out.events, out.triggers);
  out.stats = decoder.stats();
  return out;
}

inline Decoded decode_all(Decoder& decoder, std::span<const std::uint8_t> bytes) {
  return decode_chunked(decoder, bytes, [] { return std::size_t{0}; });
}

inline Decoded decode_random_chunks(Decoder& decoder, std::span<const std::uint8_t> bytes,
                                    std::uint32_t seed, std::size_t max_chunk = 4096) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> size(1, max_chunk);
  return decode_chunked(decoder, bytes, [&] { return size(rng); });
}

/// Little-endian bytes of 16/32/64-bit words.
template <class T>
std::vector<std::uint8_t> le_bytes(std::initializer_list<T> words) {
  std::vector<std::uint8_t> out;
  for (T w : words) {
    for (std::size_t i = 0; i < sizeof(T); ++i)
      out.push_back(static_cast<std::uint8_t>(w >> (8 * i)));
  }
  return out;
}

inline Event ev(std::int64_t t, std::uint16_t x, std::uint16_t y, int p) {
  return Event{Microseconds{t}, x, y, p != 0 ? Polarity::kOn : Polarity::kOff};
}

inline TriggerEvent trig(std::int64_t t, std::uint8_t channel, std::uint8_t value) {
  return TriggerEvent{Microseconds{t}, channel, value};
}

}  // namespace evfuse::io::test

namespace evfuse {
inline void PrintTo(const Event& e, std::ostream* os) {
  *os << "{t=" << e.t.count() << " x=" << e.x << " y=" << e.y << " p=" << static_cast<int>(e.p)
      << "}";
}
inline void PrintTo(const TriggerEvent& e, std::ostream* os) {
  *os << "{t=" << e.t.count() << " ch=" << static_cast<int>(e.channel)
      << " v=" << static_cast<int>(e.value) << "}";
}
}  // namespace evfuse
