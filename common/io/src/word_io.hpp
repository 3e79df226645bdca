#pragma once
// Little-endian word loading and chunk framing shared by the binary decoders (not installed).

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "evfuse/core/event.hpp"
#include "evfuse/io/decoder.hpp"

namespace evfuse::io::detail {

template <class T>
constexpr T byteswap(T v) noexcept {
  T out = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    out = static_cast<T>((out << 8) | ((v >> (8 * i)) & 0xFF));
  }
  return out;
}

/// Loads a little-endian T from possibly unaligned memory.
template <class T>
inline T load_le(const std::uint8_t* p) noexcept {
  T v;
  std::memcpy(&v, p, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) v = byteswap(v);
  return v;
}

/// Splits `chunk` into whole W-byte words, completing a carried partial word first and keeping
/// the tail for the next call. `block(p, n)` receives n consecutive words at p.
template <std::size_t W, class Block>
void frame_words(WordCarry<W>& carry, std::span<const std::uint8_t> chunk, Block&& block) {
  const std::uint8_t* p = chunk.data();
  std::size_t left = chunk.size();
  if (carry.size != 0) {
    const std::size_t take = std::min(W - carry.size, left);
    std::memcpy(carry.bytes.data() + carry.size, p, take);
    carry.size += take;
    p += take;
    left -= take;
    if (carry.size < W) return;
    block(carry.bytes.data(), std::size_t{1});
    carry.size = 0;
  }
  const std::size_t n = left / W;
  if (n != 0) block(p, n);
  p += n * W;
  left -= n * W;
  if (left != 0) std::memcpy(carry.bytes.data(), p, left);
  carry.size = left;
}

/// Makes room for `extra` more elements with geometric growth (push_back then never reallocates).
template <class T>
inline void reserve_more(std::vector<T>& v, std::size_t extra) {
  const std::size_t need = v.size() + extra;
  if (need > v.capacity()) v.reserve(std::max(need, 2 * v.capacity()));
}

/// Extends a `bits`-wide time-high counter to 64 bits: a step that looks like more than half the
/// range backward is a forward wrap, one that looks like more than half forward is a backward
/// step across a wrap (never below 0); other steps are taken as given.
template <unsigned Bits>
inline std::int64_t extend_time_high(std::int64_t current, std::uint32_t field,
                                     std::uint64_t& wraps) noexcept {
  constexpr std::int64_t kRange = std::int64_t{1} << Bits;
  constexpr std::int64_t kMask = kRange - 1;
  const std::int64_t epoch = current & ~kMask;
  std::int64_t next = epoch | static_cast<std::int64_t>(field);
  if (current - next > kRange / 2) {
    next += kRange;
    ++wraps;
  } else if (next - current > kRange / 2 && next >= kRange) {
    next -= kRange;
  }
  return next;
}

constexpr std::uint32_t kCoordLimit = 2048;  ///< 11-bit x/y fields of the RAW formats.

/// x/y limits: the geometry when known, else the format's field range.
inline std::uint32_t limit(std::uint16_t dim, std::uint32_t field_limit) noexcept {
  return dim != 0 ? dim : field_limit;
}

/// Feeds the whole words of `chunk` to `words(p, n)` (see frame_words) and adds the chunk's
/// bytes and the events and triggers it appended to `stats`.
template <std::size_t W, class Words>
void decode_chunk(WordCarry<W>& carry, std::span<const std::uint8_t> chunk, DecodeStats& stats,
                  const std::vector<Event>& events, const std::vector<TriggerEvent>& triggers,
                  Words&& words) {
  stats.bytes += chunk.size();
  const std::size_t events_before = events.size();
  const std::size_t triggers_before = triggers.size();
  frame_words(carry, chunk, words);
  stats.events += events.size() - events_before;
  stats.triggers += triggers.size() - triggers_before;
}

/// Until `synced`, skips words (counted in stats.skipped_words) up to the first one whose type
/// (the top 4 bits) is `time_high`; returns the index of the first word to decode.
template <class Word>
std::size_t sync_to_time_high(const std::uint8_t* p, std::size_t n, unsigned time_high,
                              bool& synced, DecodeStats& stats) {
  constexpr int kTypeShift = 8 * sizeof(Word) - 4;
  std::size_t i = 0;
  while (!synced && i < n) {
    if ((load_le<Word>(p + sizeof(Word) * i) >> kTypeShift) == time_high) {
      synced = true;
      break;
    }
    ++stats.skipped_words;
    ++i;
  }
  return i;
}

}  // namespace evfuse::io::detail
