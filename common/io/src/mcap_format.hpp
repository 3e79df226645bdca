#pragma once
// MCAP wire format shared by the writer and the reader (not installed): opcodes, the magic, a
// growable byte buffer without zero-initialisation, little-endian put/get with bounds checks and
// a slicing-by-16 CRC32 (the zlib/IEEE polynomial MCAP uses).

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace evfuse::io::mcap::detail {

inline constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

/// Record opcodes (spec "Records").
enum Op : std::uint8_t {
  kOpHeader = 0x01,
  kOpFooter = 0x02,
  kOpSchema = 0x03,
  kOpChannel = 0x04,
  kOpMessage = 0x05,
  kOpChunk = 0x06,
  kOpMessageIndex = 0x07,
  kOpChunkIndex = 0x08,
  kOpStatistics = 0x0B,
  kOpSummaryOffset = 0x0E,
  kOpDataEnd = 0x0F,
};

inline constexpr std::size_t kRecordPrefix = 9;   ///< opcode u8 + length u64
inline constexpr std::size_t kMessageFixed = 22;  ///< channel, sequence, log, publish time
inline constexpr std::size_t kFooterBody = 20;    ///< two u64 offsets + u32 crc
inline constexpr std::size_t kFooterRecord = kRecordPrefix + kFooterBody;

// ---------------------------------------------------------------------------------------------
// CRC32 (reflected 0xEDB88320, init and final xor 0xFFFFFFFF), slicing by 16.

template <class T>
constexpr T bswap(T v) noexcept {
  T out = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out = static_cast<T>((out << 8) | ((v >> (8 * i)) & 0xFF));
  return out;
}

using CrcTables = std::array<std::array<std::uint32_t, 256>, 16>;

consteval CrcTables make_crc_tables() {
  CrcTables t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
    t[0][i] = c;
  }
  for (std::size_t s = 1; s < 16; ++s) {
    for (std::size_t i = 0; i < 256; ++i) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFF];
  }
  return t;
}

inline constexpr CrcTables kCrcTables = make_crc_tables();

inline std::uint32_t load32_le(const std::uint8_t* p) noexcept {
  std::uint32_t v;
  std::memcpy(&v, p, sizeof v);
  if constexpr (std::endian::native == std::endian::big) v = bswap(v);
  return v;
}

/// Continues a CRC32: crc32(b, crc32(a)) == crc32(a + b); crc32({}) == 0.
inline std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t prev = 0) noexcept {
  const auto& t = kCrcTables;
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::uint32_t c = ~prev;
  while (size >= 16) {
    const std::uint32_t a = load32_le(p) ^ c;
    const std::uint32_t b = load32_le(p + 4);
    const std::uint32_t d = load32_le(p + 8);
    const std::uint32_t e = load32_le(p + 12);
    c = t[15][a & 0xFF] ^ t[14][(a >> 8) & 0xFF] ^ t[13][(a >> 16) & 0xFF] ^ t[12][a >> 24] ^
        t[11][b & 0xFF] ^ t[10][(b >> 8) & 0xFF] ^ t[9][(b >> 16) & 0xFF] ^ t[8][b >> 24] ^
        t[7][d & 0xFF] ^ t[6][(d >> 8) & 0xFF] ^ t[5][(d >> 16) & 0xFF] ^ t[4][d >> 24] ^
        t[3][e & 0xFF] ^ t[2][(e >> 8) & 0xFF] ^ t[1][(e >> 16) & 0xFF] ^ t[0][e >> 24];
    p += 16;
    size -= 16;
  }
  while (size-- > 0) c = (c >> 8) ^ t[0][(c ^ *p++) & 0xFF];
  return ~c;
}

/// A linear map of the CRC register over GF(2): column i is the image of bit i.
using CrcMatrix = std::array<std::uint32_t, 32>;

inline std::uint32_t crc_apply(const CrcMatrix& m, std::uint32_t v) noexcept {
  std::uint32_t r = 0;
  for (std::size_t i = 0; v != 0; ++i, v >>= 1) {
    if (v & 1u) r ^= m[i];
  }
  return r;
}

/// The register maps of 2^k zero bytes, k = 0..63 (each the square of the one before).
inline const std::array<CrcMatrix, 64>& crc_zero_powers() {
  static const std::array<CrcMatrix, 64> powers = [] {
    std::array<CrcMatrix, 64> p{};
    for (std::size_t i = 0; i < 32; ++i) {
      const std::uint32_t c = 1u << i;
      p[0][i] = (c >> 8) ^ kCrcTables[0][c & 0xFF];
    }
    for (std::size_t k = 1; k < 64; ++k) {
      for (std::size_t i = 0; i < 32; ++i) p[k][i] = crc_apply(p[k - 1], p[k - 1][i]);
    }
    return p;
  }();
  return powers;
}

/// crc32 continued over `n` zero bytes, in O(log n): equal to crc32(zeros, n, prev).
inline std::uint32_t crc32_zeros(std::uint32_t prev, std::uint64_t n) noexcept {
  const auto& powers = crc_zero_powers();
  std::uint32_t c = ~prev;
  for (std::size_t k = 0; n != 0; ++k, n >>= 1) {
    if (n & 1u) c = crc_apply(powers[k], c);
  }
  return ~c;
}

// ---------------------------------------------------------------------------------------------
// A byte buffer that grows without zero-filling (the writer copies hundreds of MB/s through it).

class ByteBuffer {
 public:
  std::byte* data() noexcept { return data_.get(); }
  const std::byte* data() const noexcept { return data_.get(); }
  std::size_t size() const noexcept { return size_; }
  std::size_t capacity() const noexcept { return capacity_; }
  bool empty() const noexcept { return size_ == 0; }
  void clear() noexcept { size_ = 0; }
  std::span<const std::byte> view() const noexcept { return {data_.get(), size_}; }

  /// Ensures capacity >= n (keeps the contents).
  void reserve(std::size_t n) {
    if (n <= capacity_) return;
    std::unique_ptr<std::byte[]> bigger(new std::byte[n]);
    if (size_ != 0) std::memcpy(bigger.get(), data_.get(), size_);
    data_ = std::move(bigger);
    capacity_ = n;
  }
  /// Sets the size to n; new bytes are uninitialised.
  void resize_uninit(std::size_t n) {
    if (n > capacity_) reserve(std::max(n, capacity_ + capacity_ / 2));
    size_ = n;
  }
  /// Appends n uninitialised bytes and returns where they start.
  std::byte* grow(std::size_t n) {
    const std::size_t at = size_;
    resize_uninit(size_ + n);
    return data_.get() + at;
  }
  void append(const void* p, std::size_t n) {
    if (n != 0) std::memcpy(grow(n), p, n);
  }
  void append_zeros(std::size_t n) {
    if (n != 0) std::memset(grow(n), 0, n);
  }

  void put_u8(std::uint8_t v) { append(&v, 1); }
  void put_u16(std::uint16_t v) { put_le(v); }
  void put_u32(std::uint32_t v) { put_le(v); }
  void put_u64(std::uint64_t v) { put_le(v); }
  void put_str(std::string_view s) {
    put_u32(static_cast<std::uint32_t>(s.size()));
    append(s.data(), s.size());
  }
  /// Writes a little-endian u64 at byte offset `at` (patching a length written earlier).
  void patch_u64(std::size_t at, std::uint64_t v) noexcept { store(data_.get() + at, v); }
  void patch_u32(std::size_t at, std::uint32_t v) noexcept { store(data_.get() + at, v); }

 private:
  template <class T>
  static void store(std::byte* p, T v) noexcept {
    if constexpr (std::endian::native == std::endian::big) v = bswap(v);
    std::memcpy(p, &v, sizeof v);
  }
  template <class T>
  void put_le(T v) {
    store(grow(sizeof v), v);
  }

  std::unique_ptr<std::byte[]> data_;
  std::size_t size_ = 0;
  std::size_t capacity_ = 0;
};

/// Starts a record: opcode and a length placeholder; returns the placeholder's offset for
/// end_record().
inline std::size_t begin_record(ByteBuffer& b, std::uint8_t op) {
  b.put_u8(op);
  const std::size_t at = b.size();
  b.put_u64(0);
  return at;
}
inline void end_record(ByteBuffer& b, std::size_t length_at) {
  b.patch_u64(length_at, b.size() - length_at - 8);
}

// ---------------------------------------------------------------------------------------------
// Bounds-checked little-endian reading. Any read past the end sets !ok() and yields zeros.

class Cursor {
 public:
  explicit Cursor(std::span<const std::byte> bytes) noexcept : bytes_(bytes) {}
  bool ok() const noexcept { return ok_; }
  std::size_t pos() const noexcept { return pos_; }
  std::size_t left() const noexcept { return bytes_.size() - pos_; }
  void fail() noexcept { ok_ = false; }

  std::uint8_t u8() noexcept { return get<std::uint8_t>(); }
  std::uint16_t u16() noexcept { return get<std::uint16_t>(); }
  std::uint32_t u32() noexcept { return get<std::uint32_t>(); }
  std::uint64_t u64() noexcept { return get<std::uint64_t>(); }

  /// n raw bytes (empty and !ok() when fewer are left).
  std::span<const std::byte> take(std::uint64_t n) noexcept {
    if (!ok_ || n > left()) {
      ok_ = false;
      return {};
    }
    auto out = bytes_.subspan(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return out;
  }
  /// A u32-length-prefixed string or byte array.
  std::string str() {
    const auto s = take(u32());
    return std::string(reinterpret_cast<const char*>(s.data()), s.size());
  }
  /// The body of a u32-byte-length-prefixed array or map, as its own cursor.
  Cursor sub32() noexcept {
    Cursor c(take(u32()));
    c.ok_ = ok_;
    return c;
  }

 private:
  template <class T>
  T get() noexcept {
    const auto s = take(sizeof(T));
    if (s.size() != sizeof(T)) return T{0};
    T v;
    std::memcpy(&v, s.data(), sizeof v);
    if constexpr (std::endian::native == std::endian::big && sizeof(T) > 1) v = bswap(v);
    return v;
  }

  std::span<const std::byte> bytes_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace evfuse::io::mcap::detail
