// libFuzzer target: EVT 3.0 encoder. Bytes become a time-ordered stream of events and triggers
// (7 bytes each); decode(encode(x)) must give x back exactly, whatever the chunking.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "evfuse/io/evt3_decoder.hpp"
#include "evfuse/io/evt3_encoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace io = evfuse::io;
  std::vector<evfuse::Event> events;
  std::vector<evfuse::TriggerEvent> triggers;
  std::int64_t t = 0;
  for (std::size_t i = 0; i + 7 <= size; i += 7) {
    const std::uint8_t* r = data + i;
    // dt: mostly 0 (same-time runs), sometimes big jumps (wraps, long gaps).
    const std::uint32_t dt = r[0] < 128   ? 0u
                             : r[0] < 240 ? r[1]
                             : r[0] < 252 ? std::uint32_t{r[1]} << 14
                                          : std::uint32_t{r[1]} << 20;
    t += dt;
    const auto x = static_cast<std::uint16_t>((r[2] | r[3] << 8) & 0x7FF);
    const auto y = static_cast<std::uint16_t>((r[4] | r[5] << 8) & 0x7FF);
    if ((r[6] & 0xF0) == 0xF0) {
      triggers.push_back({evfuse::Microseconds{t}, static_cast<std::uint8_t>(r[6] & 0x0F),
                          static_cast<std::uint8_t>(r[5] & 1)});
    } else {
      events.push_back({evfuse::Microseconds{t}, x, y,
                        (r[6] & 1) != 0 ? evfuse::Polarity::kOn : evfuse::Polarity::kOff});
    }
  }
  io::Evt3Encoder encoder;
  std::vector<std::uint8_t> bytes;
  encoder.encode(events, triggers, bytes);
  if (encoder.stats().dropped != 0) __builtin_trap();
  io::Evt3Decoder decoder;
  std::vector<evfuse::Event> got;
  std::vector<evfuse::TriggerEvent> got_triggers;
  const std::size_t step = 1 + size % 13;
  for (std::size_t pos = 0; pos < bytes.size(); pos += step) {
    const std::size_t n = pos + step <= bytes.size() ? step : bytes.size() - pos;
    decoder.decode(std::span<const std::uint8_t>(bytes).subspan(pos, n), got, got_triggers);
  }
  decoder.finish(got, got_triggers);
  if (got != events || got_triggers != triggers || decoder.stats().errors != 0) __builtin_trap();
  return 0;
}
