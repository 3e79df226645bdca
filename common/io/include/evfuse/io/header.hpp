#pragma once
/// @file
/// @brief Parsing of the text headers that precede event data: Prophesee RAW `% key value`
/// lines, DAT `%` lines followed by the event type/size bytes, and leading `#` comments of text
/// files.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "evfuse/core/event.hpp"
#include "evfuse/core/result.hpp"
#include "evfuse/io/format.hpp"

namespace evfuse::io {

/// @brief Which header convention to apply.
enum class HeaderStyle : std::uint8_t {
  kRaw,   ///< Lines beginning with "% "; an optional "% end" line closes the header.
  kDat,   ///< Lines beginning with '%', then 1 byte event type and 1 byte event size.
  kText,  ///< Leading lines beginning with '#' (comments; may carry geometry).
};

/// @brief What a header said.
struct FileHeader {
  /// @brief `key value` pairs in file order (key = first word after the marker).
  std::vector<std::pair<std::string, std::string>> fields;
  /// @brief Offset of the first payload byte (after the DAT type/size bytes for kDat).
  std::size_t data_offset = 0;
  /// @brief Format the header names (`% evt 3.0`, `% format EVT3;...`), else kUnknown.
  Format format = Format::kUnknown;
  /// @brief Geometry from `geometry WxH`, `format ...;width=;height=`, `Width`/`Height`, or
  /// inferred from the sensor generation (`plugin_name`, `sensor_generation`); {0,0} if unknown.
  SensorSize geometry{};
  /// @brief DAT only: event type byte and record size byte.
  std::uint8_t dat_event_type = 0;
  std::uint8_t dat_event_size = 0;
  /// @brief Fields that were present but unusable ("'% evt 9.9': unknown format ..."), for the
  /// errors of readers that then lack a format or geometry.
  std::vector<std::string> problems;

  /// @brief Value of the first field named `key` (case-insensitive), or empty.
  std::string_view field(std::string_view key) const noexcept;
};

/// @brief Parses the header at the start of `bytes`, which must hold the whole header (a header
/// that runs to the end of `bytes` is taken as complete: a header-only file). Never reads past
/// `bytes`. Fails only for a DAT header without the two type/size bytes.
Result<FileHeader> parse_header(std::span<const std::uint8_t> bytes, HeaderStyle style);

/// @brief The header style a format uses.
HeaderStyle header_style(Format format) noexcept;

/// @brief Sensor geometry implied by a Prophesee sensor/plugin name ("hal_plugin_gen41_evk3",
/// "gen3", "imx636", "genx320", ...), or {0,0} when not recognised.
SensorSize geometry_from_generation(std::string_view name) noexcept;

}  // namespace evfuse::io
