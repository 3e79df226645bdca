#pragma once
// Helpers shared by the evfuse_sim tests: small runs in a temporary folder, reading them back.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "evfuse/io/openlabel.hpp"
#include "evfuse/io/reader.hpp"
#include "evfuse/sim/simulator.hpp"

namespace evfuse::sim::test {

/// File name of RGB frame i: 000000.png, ...
inline std::string frame_file(std::size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06zu.png", i);
  return buf;
}

/// A temporary folder removed at the end of the test.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& tag) {
    path = std::filesystem::temp_directory_path() /
           ("evfuse-sim-" + std::to_string(getpid()) + "-" + tag);
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

/// Small, fast settings: reduced RGB size, 25 fps.
inline SimParams small_params(Illumination scene, double seconds, std::uint64_t seed = 1) {
  SimParams p;
  p.scene.illumination = scene;
  p.scene.duration_s = seconds;
  p.scene.seed = seed;
  p.rgb_size = {960, 600};
  p.rgb_fps = 25;
  return p;
}

struct Decoded {
  std::vector<Event> events;
  SensorSize geometry;
  std::uint64_t errors = 0;
};

inline Decoded decode(const std::filesystem::path& raw) {
  Decoded d;
  io::EventFileReader reader;
  const Status s = reader.open(raw);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
  if (!s.ok()) return d;
  std::vector<TriggerEvent> triggers;
  while (true) {
    auto n = reader.read_next(d.events, triggers);
    EXPECT_TRUE(n.ok());
    if (!n.ok() || n.value() == 0) break;
  }
  d.geometry = reader.geometry();
  d.errors = reader.stats().errors;
  return d;
}

/// Rows of rgb_timestamps.csv after the header, as (file, t_us).
inline std::vector<std::pair<std::string, std::int64_t>> read_timestamps(
    const std::filesystem::path& csv, std::string* header = nullptr) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  if (header != nullptr) *header = line;
  std::vector<std::pair<std::string, std::int64_t>> rows;
  while (std::getline(in, line)) {
    const auto comma = line.find(',');
    rows.emplace_back(line.substr(0, comma), std::stoll(line.substr(comma + 1)));
  }
  return rows;
}

inline std::vector<std::uint8_t> read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Events with begin <= t < end of a time-sorted stream.
inline std::vector<Event> window(const std::vector<Event>& sorted, Microseconds begin,
                                 Microseconds end) {
  auto lo = std::lower_bound(sorted.begin(), sorted.end(), begin,
                             [](const Event& e, Microseconds t) { return e.t < t; });
  auto hi = std::lower_bound(lo, sorted.end(), end,
                             [](const Event& e, Microseconds t) { return e.t < t; });
  return {lo, hi};
}

inline bool inside(const io::LabelBox& b, double x, double y, double margin = 0) {
  return std::abs(x - b.x_center) <= b.width / 2 + margin &&
         std::abs(y - b.y_center) <= b.height / 2 + margin;
}

}  // namespace evfuse::sim::test
