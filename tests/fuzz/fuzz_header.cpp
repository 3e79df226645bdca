// libFuzzer target: header parsing and format/geometry detection on arbitrary bytes.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "evfuse/io/format.hpp"
#include "evfuse/io/header.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace io = evfuse::io;
  const std::span<const std::uint8_t> input(data, size);
  for (const auto style : {io::HeaderStyle::kRaw, io::HeaderStyle::kDat, io::HeaderStyle::kText}) {
    auto h = io::parse_header(input, style);
    if (!h.ok()) continue;
    if (h.value().data_offset > size) __builtin_trap();
    for (const auto& [key, value] : h.value().fields) (void)h.value().field(key);
  }
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  (void)io::parse_format(text);
  (void)io::format_from_extension(text);
  (void)io::geometry_from_generation(text);
  return 0;
}
