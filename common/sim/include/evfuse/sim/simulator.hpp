#pragma once
/// @file
/// @brief `evfuse simulate`: a synthetic roadside recording with ground truth, and the
/// conversion of a real video into events seen from a second, transformed viewpoint.
///
/// Output layout (other commands and tests rely on it):
/// - `DIR/rgb/NNNNNN.png` — RGB frames (8-bit BGR, gamma 1/2.2), frame i at
///   t_us = t0 + round(i * 1e6 / fps), t0 = kFirstFrameUs, exposure centred on t_us;
/// - `DIR/rgb_timestamps.csv` — header `frame,t_us`, `frame` = the PNG's file name;
/// - `DIR/rgb_shake.csv` — `frame,dx_px,dy_px`, the RGB camera shake per frame (only when on);
/// - `DIR/events.raw` — Prophesee EVT 3.0, microseconds on the same time base as t_us;
/// - `DIR/calibration_gt.yaml` — `transform`: 9 numbers, row-major, event pixel -> RGB pixel;
/// - `DIR/labels_rgb.json` (L-RGB: every object in view, RGB pixels) and `DIR/labels_eb.json`
///   (L-EB: moving objects only, event-camera pixels), OpenLABEL 1.0.0 (evfuse/io/openlabel.hpp);
/// - `DIR/gallery/` — with `gallery`: `<scene>_rgb.png`, `<scene>_events.png` (events of
///   the 5 ms centred on the middle frame), `<scene>_overlay.png` (events warped with the ground
///   truth onto the RGB frame, L-RGB boxes of moving objects).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "evfuse/config/issues.hpp"
#include "evfuse/core/result.hpp"
#include "evfuse/core/time.hpp"
#include "evfuse/sim/event_generator.hpp"
#include "evfuse/sim/event_stats.hpp"
#include "evfuse/sim/geometry.hpp"
#include "evfuse/sim/scene.hpp"

namespace evfuse::sim {

/// @brief Time of RGB frame 0 (events start at 0, so a window before frame 0 exists).
inline constexpr Microseconds kFirstFrameUs{20'000};

/// @brief Called with the completed fraction (0..1) and a short status line.
using Progress = std::function<void(double fraction, const std::string& status)>;

/// @brief Everything `evfuse simulate` can set.
struct SimParams {
  SceneParams scene;
  cv::Size rgb_size{1920, 1200};
  double rgb_fps = 50;
  double exposure_ms = 0;  ///< 0 = per scene: day 4, night-lit 10, night-dark 16 (<= 1 / fps).
  cv::Size event_size{640, 480};
  Microseconds event_step{1000};  ///< Sampling period of the event view's log intensity.
  std::optional<Mat3> transform;  ///< Event -> RGB; default_event_to_rgb(fill 1) when unset.
  geometry::TransformModel model = geometry::TransformModel::kHomography;
  double shake_px = 0;             ///< RGB camera shake amplitude, px (0 = off).
  bool noise = true;               ///< RGB sensor noise, event background noise and hot pixels.
  double background_rate_hz = -1;  ///< Event noise per pixel; < 0 = per scene (0.05/0.2/0.5).
  EventGenerator::Params sensor;   ///< Thresholds, refractory, hot pixels (sensor size and
                                   ///< noise rate are set from the fields above).
  bool gallery = false;

  /// @brief All ranges, with keys named after the command-line options.
  config::Issues validate() const;
  /// @brief The event -> RGB transform in use.
  Mat3 event_to_rgb() const;
};

/// @brief What a run produced.
struct SimSummary {
  std::vector<std::string> files;  ///< Relative to the output folder.
  int frames = 0;
  EventStats events;
  Mat3 transform;
  int moving_objects = 0;    ///< Including trailers.
  int standing_objects = 0;  ///< Standing traffic (never moving) + vehicles that start later.
  int parked_vehicles = 0;
  std::uint64_t rgb_boxes = 0;  ///< Boxes in labels_rgb.json.
  std::uint64_t eb_boxes = 0;   ///< Boxes in labels_eb.json.
  double wall_s = 0;
};

/// @brief Runs the simulation into `out_dir` (created; existing files are overwritten).
Result<SimSummary> simulate(const SimParams& params, const std::filesystem::path& out_dir,
                            const Progress& progress = {});

/// @brief Settings of the video-to-events conversion.
struct VideoParams {
  std::filesystem::path video;
  cv::Size event_size{640, 480};
  std::optional<Mat3> transform;  ///< Event -> video pixel; default_event_to_rgb(fill 0.9).
  geometry::TransformModel model = geometry::TransformModel::kHomography;
  double seconds = 0;  ///< 0 = the whole video.
  double fps = 0;      ///< 0 = the video's own rate.
  bool noise = true;
  double background_rate_hz = 0.05;
  EventGenerator::Params sensor;
  std::uint64_t seed = 1;
  bool gallery = false;

  /// @brief Ranges (the video itself is checked when opened).
  config::Issues validate() const;
};

/// @brief Converts a video: RGB frames = the video's frames (PNG), events from the frames
/// warped into the event view with the inverse of the transform, log intensity interpolated
/// linearly between frames (no motion interpolation: an object that moves far between two
/// frames fades out and in). Labels files are written without objects (metadata says so).
Result<SimSummary> video_to_events(const VideoParams& params, const std::filesystem::path& out_dir,
                                   const Progress& progress = {});

}  // namespace evfuse::sim
