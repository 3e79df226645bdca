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
};

/// @brief What was exported.
struct ExportReport {
  std::string topic;
  std::string type;
  std::string format;  ///< png | evt3 | openlabel | jsonl
  std::uint64_t messages = 0;
  std::uint64_t errors = 0;                  ///< messages that did not decode (skipped)
  std::uint64_t events = 0;                  ///< events exported (EVT 3.0)
  std::vector<std::filesystem::path> files;  ///< the main output (the frames: their folder)
};

/// @brief Exports every message of `topic`; the error names the file, topic or output.
Result<ExportReport> export_topic(const ExportOptions& options);

}  // namespace evfuse::playback
