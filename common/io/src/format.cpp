#include "evfuse/io/format.hpp"

#include <string>

#include "text_util.hpp"

namespace evfuse::io {

std::string_view to_string(Format format) noexcept {
  switch (format) {
    case Format::kEvt2:
      return "evt2";
    case Format::kEvt21:
      return "evt21";
    case Format::kEvt3:
      return "evt3";
    case Format::kDat:
      return "dat";
    case Format::kText:
      return "text";
    case Format::kUnknown:
      break;
  }
  return "unknown";
}

std::optional<Format> parse_format(std::string_view name) noexcept {
  const std::string n = detail::to_lower(detail::trim(name));
  if (n == "evt2" || n == "evt2.0" || n == "evt 2.0") return Format::kEvt2;
  if (n == "evt21" || n == "evt2.1" || n == "evt 2.1") return Format::kEvt21;
  if (n == "evt3" || n == "evt3.0" || n == "evt 3.0") return Format::kEvt3;
  if (n == "dat") return Format::kDat;
  if (n == "text" || n == "txt" || n == "csv") return Format::kText;
  return std::nullopt;
}

Format format_from_extension(std::string_view filename) noexcept {
  const std::string n = detail::to_lower(filename);
  const auto ends_with = [&n](std::string_view s) { return n.ends_with(s); };
  const auto has = [&n](std::string_view s) { return n.find(s) != std::string::npos; };
  if (ends_with(".dat")) return Format::kDat;
  if (ends_with(".txt") || ends_with(".csv") || ends_with(".text")) return Format::kText;
  if (ends_with(".evt3") || has(".evt3.")) return Format::kEvt3;
  if (ends_with(".evt21") || has(".evt21.")) return Format::kEvt21;
  if (ends_with(".evt2") || has(".evt2.")) return Format::kEvt2;
  return Format::kUnknown;
}

std::size_t word_size(Format format) noexcept {
  switch (format) {
    case Format::kEvt2:
      return 4;
    case Format::kEvt21:
    case Format::kDat:
      return 8;
    case Format::kEvt3:
      return 2;
    case Format::kText:
      return 1;
    case Format::kUnknown:
      break;
  }
  return 0;
}

}  // namespace evfuse::io
