#include <chrono>
#include <fstream>
#include <iostream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "evfuse/core/checksum.hpp"
#include "evfuse/events/accumulator.hpp"
#include "evfuse/events/spatiotemporal_filter.hpp"
#include "evfuse/io/decoder.hpp"
#include "evfuse/io/reader.hpp"

namespace evfuse::cli {

namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

/// @brief A recording held in memory: payload bytes, format, geometry and its decoded events.
struct Recording {
  std::string name;
  io::Format format{};
  SensorSize sensor{};
  std::vector<std::uint8_t> payload;
  std::vector<Event> events;
};

Result<Recording> load(const std::filesystem::path& path) {
  io::EventFileReader reader;
  if (Status s = reader.open(path); !s) return s.error();
  Recording r{path.filename().string(), reader.format(), reader.geometry(), {}, {}};
  if (r.sensor.width == 0) return Error{path.string() + ": no sensor geometry in the header"};
  std::ifstream in(path, std::ios::binary);
  std::vector<std::uint8_t> all((std::istreambuf_iterator<char>(in)), {});
  r.payload.assign(all.begin() + static_cast<std::ptrdiff_t>(reader.header().data_offset),
                   all.end());
  std::vector<TriggerEvent> trig;
  auto dec = io::make_decoder(r.format, r.sensor);
  dec->decode(r.payload, r.events, trig);
  dec->finish(r.events, trig);
  return r;
}

/// @brief Median over `trials` of items/s, each trial repeating `fn` for >= min_s seconds.
template <class F>
double rate(std::size_t items_per_call, F&& fn, int trials = 5, double min_s = 0.2) {
  std::vector<double> rates;
  for (int t = 0; t < trials; ++t) {
    std::size_t calls = 0;
    const auto t0 = Clock::now();
    double elapsed = 0;
    do {
      fn();
      ++calls;
      elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    } while (elapsed < min_s);
    rates.push_back(static_cast<double>(items_per_call * calls) / elapsed);
  }
  std::sort(rates.begin(), rates.end());
  return rates[rates.size() / 2];
}

events::SpatiotemporalFilter::Params paper_filter(SensorSize s) {
  return {s, 2, 2, Microseconds(10'000), 30};
}

events::Accumulator::Params paper_frames(SensorSize s) {
  events::Accumulator::Params a;
  a.sensor = s;
  a.window = Microseconds(5000);
  a.period = Microseconds(20'000);  // 50 Hz, the RGB camera's rate
  return a;
}

/// @brief `passes` back-to-back repeats of the recording, each shifted to start 10 ms after the
/// previous one ended, so time keeps increasing as in a live stream.
std::vector<Event> looped(const std::vector<Event>& ev, std::size_t passes, Microseconds& shift) {
  shift = ev.back().t - ev.front().t + Microseconds(10'000);
  std::vector<Event> out;
  out.reserve(ev.size() * passes);
  for (std::size_t k = 0; k < passes; ++k) {
    for (Event e : ev) {
      e.t += shift * static_cast<std::int64_t>(k);
      out.push_back(e);
    }
  }
  return out;
}

/// @brief Median of 3 timed runs of `run` (after one warm-up run); `prepare` is not timed.
template <class Prepare, class Run>
double timed(std::size_t items, Prepare&& prepare, Run&& run) {
  std::vector<double> rates;
  for (int t = 0; t < 4; ++t) {
    prepare();
    const auto t0 = Clock::now();
    run();
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (t > 0) rates.push_back(static_cast<double>(items) / s);
  }
  std::sort(rates.begin(), rates.end());
  return rates[1];
}

json measure(const Recording& r) {
  const std::size_t n = r.events.size();
  const std::size_t passes = std::max<std::size_t>(1, 2'000'000 / n);
  Microseconds shift{};
  const std::vector<Event> stream = looped(r.events, passes, shift);
  std::vector<Event> ev, kept;
  std::vector<TriggerEvent> trig;
  std::vector<events::Frame> frames;
  ev.reserve(n);
  kept.reserve(stream.size());
  auto dec = io::make_decoder(r.format, r.sensor);
  const double decode = rate(n, [&] {
    ev.clear();
    dec->reset();
    dec->decode(r.payload, ev, trig);
  });
  events::SpatiotemporalFilter filter(paper_filter(r.sensor));
  const double filt = timed(
      stream.size(), [&] { filter.reset(), kept.clear(); }, [&] { filter.process(stream, kept); });
  const std::size_t survivors = kept.size();
  std::size_t frame_count = 0;
  const double acc = timed(
      stream.size(), [&] { frames.clear(); },
      [&] {
        events::Accumulator a(paper_frames(r.sensor));
        a.push(stream, frames);
        frame_count = frames.size();
      });
  const double chain = timed(
      stream.size(), [&] { filter.reset(), frames.clear(); },
      [&] {
        events::Accumulator a(paper_frames(r.sensor));
        for (std::size_t k = 0; k < passes; ++k) {
          dec->reset();
          for (std::size_t off = 0; off < r.payload.size(); off += 1 << 16) {
            ev.clear();
            kept.clear();
            const std::size_t len = std::min<std::size_t>(1 << 16, r.payload.size() - off);
            dec->decode(std::span(r.payload).subspan(off, len), ev, trig);
            for (Event& e : ev) e.t += shift * static_cast<std::int64_t>(k);
            filter.process(ev, kept);
            a.push(kept, frames);
          }
        }
      });
  const double read_mb_s = rate(r.payload.size(),
                                [&] {
                                  volatile std::uint64_t h = checksum64(r.payload);
                                  (void)h;
                                }) /
                           1e6;
  const double sensor_s =
      static_cast<double>((shift * static_cast<std::int64_t>(passes)).count()) / 1e6;
  return {{"file", r.name},
          {"format", std::string(io::to_string(r.format))},
          {"width", r.sensor.width},
          {"height", r.sensor.height},
          {"events", n},
          {"stream_events", stream.size()},
          {"stream_sensor_s", sensor_s},
          {"spatiotemporal_kept", survivors},
          {"frames", frame_count},
          {"decode_mev_s", decode / 1e6},
          {"decode_mb_s",
           decode / 1e6 * static_cast<double>(r.payload.size()) / static_cast<double>(n)},
          {"baseline_read_mb_s", read_mb_s},
          {"spatiotemporal_mev_s", filt / 1e6},
          {"accumulate_mev_s", acc / 1e6},
          {"accumulate_frames_per_s",
           acc / static_cast<double>(stream.size()) * static_cast<double>(frame_count)},
          {"chain_mev_s", chain / 1e6},
          {"chain_realtime_factor", chain * sensor_s / static_cast<double>(stream.size())}};
}

}  // namespace

void add_bench_events(CLI::App& bench, int& exit_code) {
  auto* cmd = bench.add_subcommand(
      "events", "Single-core Mev/s of decode, spatiotemporal filter, accumulation, whole chain");
  auto files = std::make_shared<std::vector<std::string>>();
  auto as_json = std::make_shared<bool>(false);
  cmd->add_option("FILES", *files, "recordings (default: the real ones in ../shared/data/events)");
  cmd->add_flag("--json", *as_json, "print JSON");
  cmd->callback([files, as_json, &exit_code] {
    if (files->empty()) {
      const std::string d = EVFUSE_SHARED_DATA "/events/";
      *files = {d + "gen41_evk3_1280x720.evt3.raw", d + "evt3_with_triggers_1280x720.raw",
                d + "gen3_640x480.evt2.raw"};
    }
    json report = {{"goals_mev_s", {{"evt3_decode", 150}, {"spatiotemporal", 30}, {"chain", 30}}},
                   {"spatiotemporal", "E=30, 5x5 px, 10 ms (paper)"},
                   {"accumulation", "polarity, 5 ms window, 50 Hz frames"},
                   {"recordings", json::array()}};
    for (const auto& f : *files) {
      std::cerr << "bench events: " << f << std::endl;
      auto r = load(f);
      if (!r) {
        std::cerr << "evfuse bench events: " << r.error().message << "\n";
        exit_code = 1;
        return;
      }
      report["recordings"].push_back(measure(r.value()));
    }
    std::cout << report.dump(*as_json ? 2 : -1) << std::endl;
  });
}

}  // namespace evfuse::cli
