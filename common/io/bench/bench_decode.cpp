// Decode throughput of the evfuse_io decoders (single thread). Run: build/.../bench_io_decode.
// items_per_second = decoded CD events per second.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

#include "evfuse/io/decoder.hpp"
#include "evfuse/io/evt3_encoder.hpp"
#include "evfuse/io/header.hpp"

namespace {

using evfuse::Event;
using evfuse::TriggerEvent;
namespace io = evfuse::io;

std::vector<std::uint8_t> payload_of(const char* name, io::Format format) {
  const auto path = std::filesystem::path(EVFUSE_SHARED_DATA_DIR) / "events" / name;
  std::ifstream in(path, std::ios::binary);
  std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in),
                                  std::istreambuf_iterator<char>()};
  auto header = io::parse_header(bytes, io::header_style(format));
  if (!header.ok() || bytes.empty()) return {};
  bytes.erase(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(header->data_offset));
  return bytes;
}

/// Camera-like synthetic EVT3 stream: 4M events, bursts of adjacent pixels on a row.
std::vector<std::uint8_t> synthetic_evt3() {
  std::mt19937 rng(1);
  std::vector<Event> events;
  std::int64_t t = 0;
  while (events.size() < 4'000'000) {
    t += static_cast<std::int64_t>(rng() % 2);
    const auto y = static_cast<std::uint16_t>(rng() % 720);
    auto x = static_cast<std::uint16_t>(rng() % 1200);
    const auto p = (rng() & 1) != 0 ? evfuse::Polarity::kOn : evfuse::Polarity::kOff;
    for (unsigned k = 0, n = 1 + rng() % 16; k < n;
         ++k, x = static_cast<std::uint16_t>(x + 1 + rng() % 2)) {
      events.push_back(Event{evfuse::Microseconds{t}, x, y, p});
    }
  }
  io::Evt3Encoder enc;
  std::vector<std::uint8_t> out;
  enc.encode(events, {}, out);
  return out;
}

void run(benchmark::State& state, io::Format format, const std::vector<std::uint8_t>& bytes,
         std::size_t chunk) {
  if (bytes.empty()) {
    state.SkipWithError("test data not found");
    return;
  }
  auto decoder = io::make_decoder(format, evfuse::SensorSize{1280, 720});
  std::vector<Event> events;
  std::vector<TriggerEvent> triggers;
  std::uint64_t n = 0;
  for (auto _ : state) {
    decoder->reset();
    for (std::size_t pos = 0; pos < bytes.size(); pos += chunk) {
      events.clear();
      triggers.clear();
      const std::size_t len = std::min(chunk, bytes.size() - pos);
      decoder->decode(std::span(bytes).subspan(pos, len), events, triggers);
      benchmark::DoNotOptimize(events.data());
    }
    n += decoder->stats().events;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(n));
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes.size() * state.iterations()));
}

void BM_Evt3_Gen41(benchmark::State& state) {
  static const auto bytes = payload_of("gen41_evk3_1280x720.evt3.raw", io::Format::kEvt3);
  run(state, io::Format::kEvt3, bytes, static_cast<std::size_t>(state.range(0)));
}
void BM_Evt3_Triggers(benchmark::State& state) {
  static const auto bytes = payload_of("evt3_with_triggers_1280x720.raw", io::Format::kEvt3);
  run(state, io::Format::kEvt3, bytes, static_cast<std::size_t>(state.range(0)));
}
void BM_Evt3_Synthetic(benchmark::State& state) {
  static const auto bytes = synthetic_evt3();
  run(state, io::Format::kEvt3, bytes, static_cast<std::size_t>(state.range(0)));
}
void BM_Evt2_Gen3(benchmark::State& state) {
  static const auto bytes = payload_of("gen3_640x480.evt2.raw", io::Format::kEvt2);
  run(state, io::Format::kEvt2, bytes, static_cast<std::size_t>(state.range(0)));
}

BENCHMARK(BM_Evt3_Gen41)->Arg(1 << 16)->Arg(1 << 20);
BENCHMARK(BM_Evt3_Triggers)->Arg(1 << 16);
BENCHMARK(BM_Evt3_Synthetic)->Arg(1 << 16)->Arg(1 << 20);
BENCHMARK(BM_Evt2_Gen3)->Arg(1 << 16)->Arg(1 << 20);

}  // namespace

BENCHMARK_MAIN();
