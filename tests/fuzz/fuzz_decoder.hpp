#pragma once
// Shared body of the decoder fuzzers: the input is a file (header + payload, or a raw slice).
// Invariants checked (a violation traps, which libFuzzer reports as a crash):
// - chunked decoding (pseudo-random chunk sizes 1..4096 derived from the input) gives exactly the
//   same events, triggers and statistics as decoding in one piece;
// - every event lies inside the geometry; the counters match the outputs.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "evfuse/io/decoder.hpp"
#include "evfuse/io/header.hpp"

namespace evfuse::io::fuzz {

#define EVFUSE_FUZZ_CHECK(cond)    \
  do {                             \
    if (!(cond)) __builtin_trap(); \
  } while (0)

struct Output {
  std::vector<Event> events;
  std::vector<TriggerEvent> triggers;
};

inline int fuzz_decoder(Format format, const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  auto header = parse_header(input, header_style(format));
  if (!header.ok()) return 0;
  EVFUSE_FUZZ_CHECK(header.value().data_offset <= size);
  const auto payload = input.subspan(header.value().data_offset);
  const SensorSize geometry = header.value().geometry;

  auto whole = make_decoder(format, geometry);
  Output a;
  whole->decode(payload, a.events, a.triggers);
  whole->finish(a.events, a.triggers);

  auto chunked = make_decoder(format, geometry);
  Output b;
  std::uint32_t state = static_cast<std::uint32_t>(size) * 2654435761u + 1u;
  std::size_t pos = 0;
  while (pos < payload.size()) {
    state = state * 1664525u + 1013904223u;
    std::size_t n = 1 + (state >> 8) % ((state & 1) != 0 ? 7 : 4096);
    if (n > payload.size() - pos) n = payload.size() - pos;
    chunked->decode(payload.subspan(pos, n), b.events, b.triggers);
    pos += n;
  }
  chunked->finish(b.events, b.triggers);

  EVFUSE_FUZZ_CHECK(a.events == b.events);
  EVFUSE_FUZZ_CHECK(a.triggers == b.triggers);
  EVFUSE_FUZZ_CHECK(whole->stats() == chunked->stats());
  EVFUSE_FUZZ_CHECK(whole->stats().events == a.events.size());
  EVFUSE_FUZZ_CHECK(whole->stats().triggers == a.triggers.size());
  EVFUSE_FUZZ_CHECK(whole->stats().bytes == payload.size());
  for (const Event& e : a.events) {
    if (geometry.width != 0) EVFUSE_FUZZ_CHECK(e.x < geometry.width);
    if (geometry.height != 0) EVFUSE_FUZZ_CHECK(e.y < geometry.height);
    EVFUSE_FUZZ_CHECK(e.p == Polarity::kOff || e.p == Polarity::kOn);
  }
  // reset() really starts over.
  whole->reset();
  EVFUSE_FUZZ_CHECK(whole->stats() == DecodeStats{});
  return 0;
}

}  // namespace evfuse::io::fuzz
