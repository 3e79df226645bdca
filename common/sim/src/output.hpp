#pragma once
// Private helpers of evfuse_sim: the files a recording consists of.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/core/event.hpp"
#include "evfuse/core/result.hpp"
#include "evfuse/io/evt3_encoder.hpp"
#include "evfuse/io/openlabel.hpp"
#include "evfuse/sim/geometry.hpp"
#include "evfuse/sim/simulator.hpp"

namespace evfuse::sim::detail {

/// Streams events into an EVT 3.0 file.
class EventFileWriter {
 public:
  Status open(const std::filesystem::path& path, SensorSize sensor,
              const std::vector<std::pair<std::string, std::string>>& header);
  Status write(std::span<const Event> events);
  Status close();

 private:
  std::ofstream out_;
  io::Evt3Encoder encoder_;
  std::vector<std::uint8_t> buffer_;
  std::filesystem::path path_;
};

/// `frame,t_us` lines.
Status write_timestamps(const std::filesystem::path& path,
                        const std::vector<std::pair<std::string, std::int64_t>>& rows);

/// What calibration_gt.yaml says besides the transform.
struct CalibrationInfo {
  Mat3 transform;
  geometry::TransformModel model = geometry::TransformModel::kHomography;
  cv::Size event_size, rgb_size;
  std::string source;  // "simulated scene" / "video"
  std::vector<std::pair<std::string, Mat3>> extra_matrices;
  std::vector<std::pair<std::string, std::string>> extra_values;
};
Status write_calibration(const std::filesystem::path& path, const CalibrationInfo& info);

/// Gallery images of one frame: RGB, accumulated events, overlay with the transform.
Status write_gallery(const std::filesystem::path& dir, const std::string& prefix,
                     const cv::Mat& rgb, std::span<const Event> events, cv::Size event_size,
                     const Mat3& event_to_rgb, const std::vector<io::LabelBox>& boxes);

/// Removes a previous run's frames so that a folder never mixes two runs.
Status prepare_output(const std::filesystem::path& dir);

std::string frame_name(int index);

}  // namespace evfuse::sim::detail
