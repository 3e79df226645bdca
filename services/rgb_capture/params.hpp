#pragma once
/// @file
/// @brief rgb_capture configuration (deploy/config/rgb_capture.yaml).

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "evfuse/config/common_params.hpp"
#include "evfuse/vision/bayer.hpp"

namespace evfuse::rgb_capture {

/// @brief How frames are triggered.
enum class TriggerMode : std::uint8_t {
  kFreeRun,   ///< The camera runs at frame_rate_hz.
  kSoftware,  ///< The service sends a software trigger every 1 / frame_rate_hz.
  kHardware,  ///< An external signal on trigger_source (e.g. Line1) starts each frame.
};

/// @brief `camera:` — a GigE Vision camera through Aravis.
struct CameraParams {
  std::string address;  ///< IPv4 address; "" = find by serial (uses GigE discovery).
  std::string serial;   ///< Expected serial number; "" = any (checked when address is set).
  vision::PixelFormat pixel_format = vision::PixelFormat::kBayerRG8;
  cv::Rect roi;                ///< x y width height in sensor pixels; width/height 0 = full sensor.
  double exposure_us = 0;      ///< Exposure time, us.
  double gain = 0;             ///< Gain in the camera's unit (raw for GainRaw, dB for Gain).
  double frame_rate_hz = 0;    ///< Frame rate (free run) or software trigger rate.
  int packet_size = 0;         ///< GVSP packet size, bytes; 0 = negotiate the largest that works.
  int packet_delay_ticks = 0;  ///< GevSCPD inter-packet delay, camera ticks (0 = none).
  TriggerMode trigger = TriggerMode::kFreeRun;
  std::string trigger_source;    ///< Hardware trigger input (e.g. Line1).
  int buffers = 0;               ///< Stream buffers queued to Aravis.
  Nanoseconds frame_timeout{};   ///< Longest wait for one frame before checking the link.
  Nanoseconds lost_after{};      ///< No complete frame for this long: the camera is lost.
  std::size_t clock_window = 0;  ///< Frames in the camera-clock offset window.
};

/// @brief `files:` — a video file or an image folder replayed as a camera.
struct FileParams {
  std::filesystem::path path;
  std::filesystem::path timestamps_csv;  ///< "" = fps.
  double fps = 0;                        ///< 0 = the video's own rate (or the CSV).
  double speed = 1.0;  ///< 1 = recorded rate, 2 = twice as fast, 0 = as fast as possible.
  bool loop = false;
  Nanoseconds wait_for_subscribers{};  ///< Wait up to this long for a subscriber first.
  Timestamp start_at{};                ///< Recording time 0 is replayed at this time (epoch = off).
};

/// @brief `reconnect:` — what to do when the camera is missing or disappears.
struct ReconnectParams {
  bool wait_at_start = true;  ///< on_missing_at_start: wait (true) | error (false).
  Nanoseconds initial{};      ///< First retry delay.
  Nanoseconds max{};          ///< Back-off cap (the delay doubles after each failed attempt).
};

/// @brief `output:`.
struct OutputParams {
  std::string topic;
  std::uint32_t sensor_id = 0;
  std::filesystem::path undistort;    ///< Intrinsics YAML (evfuse intrinsics); "" = off.
  bool checksum = true;               ///< Fill Image.checksum (costs ~1 ms per 6.9 MB frame).
  std::filesystem::path report_path;  ///< "" = off; else a JSON run report written at exit.
};

/// @brief The whole file.
struct Params {
  config::ServiceSection service;
  config::DdsSection dds;
  std::string source;  ///< aravis | files
  CameraParams camera;
  FileParams files;
  ReconnectParams reconnect;
  OutputParams output;

  static Params from_yaml(const config::Node& root);
  config::Issues validate() const;
};

}  // namespace evfuse::rgb_capture
