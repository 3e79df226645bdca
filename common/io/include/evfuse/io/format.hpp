#pragma once
/// @file
/// @brief Event file formats understood by evfuse::io and how they are named and detected.

#include <cstdint>
#include <optional>
#include <string_view>

namespace evfuse::io {

/// @brief An event stream encoding.
enum class Format : std::uint8_t {
  kUnknown = 0,
  kEvt2,   ///< Prophesee RAW EVT 2.0: 32-bit words, one CD event per word.
  kEvt21,  ///< Prophesee RAW EVT 2.1: 64-bit little-endian words, 32-pixel vectors.
  kEvt3,   ///< Prophesee RAW EVT 3.0: 16-bit stateful, vectorised words.
  kDat,    ///< Prophesee DAT, Event2D records of 8 bytes (u32 t, u32 packed x/y/p).
  kText,   ///< Text, one `t x y p` event per line (whitespace or comma separated).
};

/// @brief Stable lower-case name: "unknown", "evt2", "evt21", "evt3", "dat", "text".
std::string_view to_string(Format format) noexcept;

/// @brief Parses a user-supplied format name (case-insensitive): evt2, evt2.0, evt21, evt2.1,
/// evt3, evt3.0, dat, text, txt, csv. Returns std::nullopt for anything else.
std::optional<Format> parse_format(std::string_view name) noexcept;

/// @brief Guesses the format from a file name: `*.evt3.raw`/`*.evt3` -> EVT3 (likewise evt2,
/// evt21), `*.dat` -> DAT, `*.txt`/`*.csv` -> text. Plain `*.raw` gives kUnknown (the header
/// must say).
Format format_from_extension(std::string_view filename) noexcept;

/// @brief Bytes per word of a binary format (2, 4, 8; 8 for a DAT record); 1 for text, 0 for
/// kUnknown.
std::size_t word_size(Format format) noexcept;

}  // namespace evfuse::io
