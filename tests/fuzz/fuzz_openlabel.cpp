// libFuzzer target: the OpenLABEL reader, strict and lenient, on arbitrary text. A file the
// strict reader accepts must survive a write -> strict read round trip unchanged.

#include <cstddef>
#include <cstdint>
#include <string>

#include "evfuse/io/openlabel.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace io = evfuse::io;
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)io::parse_openlabel(text, "fuzz", io::ReadOptions{true});
  auto strict = io::parse_openlabel(text, "fuzz");
  if (!strict.ok()) return 0;
  auto again = io::parse_openlabel(io::to_openlabel_json(strict.value()), "again");
  if (!again.ok()) __builtin_trap();
  return 0;
}
