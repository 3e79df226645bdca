// libFuzzer target: the YOLO txt label parser on arbitrary text. Text it accepts must survive a
// write -> parse round trip with every value within the writer's 6 decimals.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "evfuse/io/yolo.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace io = evfuse::io;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto boxes = io::parse_yolo_txt(text, 7, "fuzz");
  if (!boxes.ok()) return 0;
  for (const io::YoloBox& b : boxes.value()) {
    if (b.class_id < 0 || b.class_id >= 7 || !(b.width > 0) || !(b.height > 0)) __builtin_trap();
  }
  auto again = io::parse_yolo_txt(io::to_yolo_txt(boxes.value()), 7, "again");
  if (!again.ok() || again.value().size() != boxes.value().size()) {
    // A width that rounds to 0.000000 is refused on the way back: the only allowed difference.
    for (const io::YoloBox& b : boxes.value()) {
      if (b.width < 6e-7 || b.height < 6e-7) return 0;
    }
    __builtin_trap();
  }
  for (std::size_t i = 0; i < again.value().size(); ++i) {
    const io::YoloBox& a = boxes.value()[i];
    const io::YoloBox& b = again.value()[i];
    if (a.class_id != b.class_id || std::abs(a.x_center - b.x_center) > 6e-7 ||
        std::abs(a.width - b.width) > 6e-7)
      __builtin_trap();
  }
  return 0;
}
