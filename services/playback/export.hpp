#pragma once
/// @file
/// @brief `evfuse mcap export`: one recorded topic to files other tools read — images as PNG
/// frames with a `timestamps.csv` (frame,t_us: the format of `--rgb-timestamps`), event packets
/// as one EVT 3.0 RAW file (`events.raw`, read by `evfuse inspect`), detections and fused
/// objects as OpenLABEL 1.0.0 (`objects.json`), everything else (health, calibration, triggers)
/// as JSON lines (`messages.jsonl`).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "evfuse/core/result.hpp"

namespace evfuse::playback {

/// @brief What to export.
struct ExportOptions {
  std::filesystem::path file;
  std::string topic;
  std::filesystem::path out_dir;    ///< created if missing
  std::filesystem::path class_map;  ///< "" = the TUMTraf classes (class names in OpenLABEL)
  /// Images only: an event-packet topic of the same file whose packets (header stamp = common
  /// time of t_begin) put each image's stamp on the event sensor's clock, so that timestamps.csv
  /// and that topic's events.raw share one time base (what `evfuse label`, `frames` and
  /// `calibrate` need). An image stamped before the first packet is skipped (ExportReport::
  /// unmapped). "" = the common clock (the header stamp).
  std::string sensor_clock;
};

/// @brief What was exported.
struct ExportReport {
  std::string topic;
  std::string type;
  std::string format;  ///< png | evt3 | openlabel | jsonl
  std::uint64_t messages = 0;
  std::uint64_t errors = 0;                  ///< messages that did not decode (skipped)
  std::uint64_t events = 0;                  ///< events exported (EVT 3.0)
  std::uint64_t unmapped = 0;                ///< images before the first packet (sensor_clock)
  std::vector<std::filesystem::path> files;  ///< the main output (the frames: their folder)
};

/// @brief Exports every message of `topic`; the error names the file, topic or output.
Result<ExportReport> export_topic(const ExportOptions& options);

}  // namespace evfuse::playback
