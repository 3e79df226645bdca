#include "evfuse/io/header.hpp"

#include <algorithm>
#include <optional>
#include <string>

#include "text_util.hpp"

namespace evfuse::io {
namespace {

using detail::iequals;
using detail::parse_uint;
using detail::trim;

struct Line {
  std::string_view text;  ///< Without the line terminator.
  std::size_t next = 0;   ///< Offset of the following line.
};

Line line_at(std::span<const std::uint8_t> bytes, std::size_t pos) {
  const auto* begin = reinterpret_cast<const char*>(bytes.data());
  const std::string_view rest(begin + pos, bytes.size() - pos);
  const std::size_t nl = rest.find('\n');
  if (nl == std::string_view::npos) return {rest, bytes.size()};
  return {rest.substr(0, nl), pos + nl + 1};
}

bool starts_with(std::span<const std::uint8_t> bytes, std::size_t pos, std::string_view prefix) {
  if (bytes.size() - pos < prefix.size()) return false;
  return std::equal(prefix.begin(), prefix.end(), bytes.begin() + static_cast<std::ptrdiff_t>(pos),
                    [](char c, std::uint8_t b) { return static_cast<std::uint8_t>(c) == b; });
}

void add_field(std::string_view body, FileHeader& header) {
  body = trim(body);
  const std::size_t space = body.find_first_of(" \t");
  const std::string_view key = body.substr(0, space);
  const std::string_view value =
      space == std::string_view::npos ? std::string_view{} : trim(body.substr(space));
  header.fields.emplace_back(std::string(key), std::string(value));
}

std::optional<std::uint16_t> parse_dim(std::string_view s) {
  const auto v = parse_uint<std::uint32_t>(trim(s));
  if (!v || *v == 0 || *v > 65535) return std::nullopt;
  return static_cast<std::uint16_t>(*v);
}

/// "1280x720" -> {1280, 720}.
std::optional<SensorSize> parse_wxh(std::string_view s) {
  const std::size_t x = s.find_first_of("xX");
  if (x == std::string_view::npos) return std::nullopt;
  const auto w = parse_dim(s.substr(0, x));
  const auto h = parse_dim(s.substr(x + 1));
  if (!w || !h) return std::nullopt;
  return SensorSize{*w, *h};
}

/// "EVT3;height=720;width=1280": the format and, when both are present, the geometry.
void parse_format_field(std::string_view value, Format& format, std::optional<SensorSize>& size) {
  std::optional<std::uint16_t> w;
  std::optional<std::uint16_t> h;
  bool first = true;
  while (!value.empty()) {
    const std::size_t semi = value.find(';');
    const std::string_view item = trim(value.substr(0, semi));
    value = semi == std::string_view::npos ? std::string_view{} : value.substr(semi + 1);
    if (first) {
      first = false;
      if (const auto f = parse_format(item)) format = *f;
      continue;
    }
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos) continue;
    const std::string_view k = trim(item.substr(0, eq));
    if (iequals(k, "width")) w = parse_dim(item.substr(eq + 1));
    if (iequals(k, "height")) h = parse_dim(item.substr(eq + 1));
  }
  if (w && h) size = SensorSize{*w, *h};
}

/// Interprets the fields: format and geometry, explicit fields first, generation last.
void interpret(FileHeader& header) {
  Format from_format = Format::kUnknown;
  Format from_evt = Format::kUnknown;
  std::optional<SensorSize> from_format_size;
  std::optional<SensorSize> from_geometry;
  std::optional<std::uint16_t> width;
  std::optional<std::uint16_t> height;
  SensorSize from_generation{};
  for (const auto& [key, value] : header.fields) {
    if (iequals(key, "evt")) {
      if (const auto f = parse_format("evt" + std::string(value))) {
        from_evt = *f;
      } else {
        header.problems.push_back("'evt " + value +
                                  "': unknown event format (expected 2.0, 2.1 or 3.0)");
      }
    } else if (iequals(key, "format")) {
      parse_format_field(value, from_format, from_format_size);
      if (from_format == Format::kUnknown) {
        header.problems.push_back("'format " + value +
                                  "': unknown event format (expected EVT2, EVT21 or EVT3)");
      }
    } else if (iequals(key, "geometry")) {
      if (!from_geometry) from_geometry = parse_wxh(value);
      if (!from_geometry) {
        header.problems.push_back("'geometry " + value +
                                  "': not a sensor size (WxH, 1..65535 px per side)");
      }
    } else if (iequals(key, "width") || iequals(key, "height")) {
      auto& dim = iequals(key, "width") ? width : height;
      if (!dim) dim = parse_dim(value);
      if (!dim) {
        header.problems.push_back("'" + key + " " + value +
                                  "': not a sensor dimension (1..65535 px)");
      }
    } else if (iequals(key, "plugin_name") || iequals(key, "sensor_name")) {
      if (from_generation == SensorSize{}) from_generation = geometry_from_generation(value);
    } else if (iequals(key, "sensor_generation") || iequals(key, "generation")) {
      if (from_generation == SensorSize{}) {
        from_generation = geometry_from_generation("gen" + std::string(value));
      }
    }
  }
  if (header.format == Format::kUnknown) {
    header.format = from_format != Format::kUnknown ? from_format : from_evt;
  }
  if (from_format_size) {
    header.geometry = *from_format_size;
  } else if (from_geometry) {
    header.geometry = *from_geometry;
  } else if (width && height) {
    header.geometry = SensorSize{*width, *height};
  } else {
    header.geometry = from_generation;
  }
}

std::size_t skip_lines(std::span<const std::uint8_t> bytes, std::string_view marker,
                       bool stop_at_end, FileHeader& header) {
  std::size_t pos = 0;
  while (pos < bytes.size() && starts_with(bytes, pos, marker)) {
    const Line line = line_at(bytes, pos);
    const std::string_view body = line.text.substr(marker.size());
    pos = line.next;
    if (stop_at_end && iequals(trim(body), "end")) break;
    add_field(body, header);
  }
  return pos;
}

}  // namespace

std::string_view FileHeader::field(std::string_view key) const noexcept {
  for (const auto& [k, v] : fields) {
    if (iequals(k, key)) return v;
  }
  return {};
}

HeaderStyle header_style(Format format) noexcept {
  switch (format) {
    case Format::kDat:
      return HeaderStyle::kDat;
    case Format::kText:
      return HeaderStyle::kText;
    default:
      return HeaderStyle::kRaw;
  }
}

SensorSize geometry_from_generation(std::string_view name) noexcept {
  std::string n;
  for (const char c : name) {
    if (c != '.' && c != '_' && c != '-' && c != ' ') n.push_back(detail::lower(c));
  }
  const auto has = [&n](std::string_view s) { return n.find(s) != std::string::npos; };
  if (has("genx320") || has("gen320")) return {320, 320};
  if (has("imx636") || has("gen41") || has("gen40") || has("gen4")) return {1280, 720};
  if (has("gen31") || has("gen30") || has("gen3")) {
    return has("atis") ? SensorSize{480, 360} : SensorSize{640, 480};
  }
  return {};
}

Result<FileHeader> parse_header(std::span<const std::uint8_t> bytes, HeaderStyle style) {
  FileHeader header;
  switch (style) {
    case HeaderStyle::kRaw:
      header.data_offset = skip_lines(bytes, "% ", true, header);
      break;
    case HeaderStyle::kText:
      header.data_offset = skip_lines(bytes, "#", false, header);
      header.format = Format::kText;
      break;
    case HeaderStyle::kDat: {
      const std::size_t pos = skip_lines(bytes, "%", false, header);
      if (bytes.size() - pos < 2) {
        return Error{"DAT header: missing the event type and size bytes after the '%' lines"};
      }
      header.dat_event_type = bytes[pos];
      header.dat_event_size = bytes[pos + 1];
      header.data_offset = pos + 2;
      header.format = Format::kDat;
      break;
    }
  }
  interpret(header);
  return header;
}

}  // namespace evfuse::io
