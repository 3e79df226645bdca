#pragma once
/// @file
/// @brief Recorded RGB frames: a video file or a folder of images, each frame with its recording
/// time. Times come from a timestamps CSV (header `frame,t_us`; `frame` = the image file name in
/// the folder, or the frame index for a video) or from a frame rate (frame i at i / fps).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/core/result.hpp"
#include "evfuse/core/time.hpp"

namespace evfuse::vision {

/// @brief One recorded frame.
struct RecordedFrame {
  cv::Mat image;            ///< BGR8 (or grey for single-channel images), as decoded.
  Microseconds t{};         ///< Recording time (same origin as the event recording).
  std::uint64_t index = 0;  ///< Position in the recording, from 0.
  std::string name;         ///< Image file name, or the frame index for a video.
};

/// @brief One row of a timestamps CSV.
struct FrameStamp {
  std::string frame;
  Microseconds t{};
};

/// @brief Reads a timestamps CSV strictly: header `frame,t_us`, then one `name,integer` row per
/// frame with non-decreasing times. Errors name the file and line.
Result<std::vector<FrameStamp>> read_frame_stamps(const std::filesystem::path& csv);

/// @brief True for the image file extensions a folder of frames is made of (case-insensitive):
/// .png .jpg .jpeg .bmp .tif .tiff .pgm .ppm .pnm .webp.
bool is_image_file(const std::filesystem::path& p);

/// @brief Where the frames come from.
struct FrameSourceParams {
  std::filesystem::path path;            ///< A video file or a folder of images.
  std::filesystem::path timestamps_csv;  ///< "" = use fps.
  double fps = 0;  ///< Frames per second when there is no CSV; 0 = the video's own rate.
};

/// @brief Counters of a source.
struct FrameSourceStats {
  std::uint64_t frames = 0;   ///< Frames delivered.
  std::uint64_t skipped = 0;  ///< Unreadable frames skipped (counted, not fatal).
};

/// @brief A finite sequence of recorded frames.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// @brief Decodes the next frame into `out`; false at the end of the recording. Unreadable
  /// frames are skipped and counted; last_skip() says why.
  virtual bool next(RecordedFrame& out) = 0;
  /// @brief Starts again from the first frame.
  virtual Status rewind() = 0;
  /// @brief Frames in the recording (as listed; a video's container count may be approximate).
  virtual std::uint64_t size() const = 0;
  /// @brief Counters since opening.
  const FrameSourceStats& stats() const noexcept { return stats_; }
  /// @brief Why the most recent frame was skipped ("" if none was).
  const std::string& last_skip() const noexcept { return last_skip_; }

 protected:
  FrameSourceStats stats_;
  std::string last_skip_;
};

/// @brief Opens a video file or an image folder (detected from the path). Fails with a message
/// naming the path when it cannot be read, a folder holds no images, a CSV names a missing image,
/// or no frame rate is known.
Result<std::unique_ptr<FrameSource>> open_frame_source(const FrameSourceParams& params);

}  // namespace evfuse::vision
