#pragma once
/// @file
/// @brief The detector's core, shared by the service and `evfuse detect` (no DDS, no IDL types):
/// picks the newest waiting image, runs a detect::Backend on it and returns the detection list
/// stamped like the image; counts stale, overwritten and rejected images and backend errors, and
/// keeps stage-time percentiles over a window of recent frames.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/core/detection.hpp"
#include "evfuse/core/result.hpp"
#include "evfuse/core/time.hpp"
#include "evfuse/detect/backend.hpp"

namespace evfuse::detector {

/// @brief Most detections in one published list (the capacity of a detections sample; the
/// service checks at compile time that wire::kMaxDetections agrees).
inline constexpr std::size_t kMaxDetections = 512;

/// @brief What an image says about itself: capture time on the common clock, the writer's
/// sequence number, the sensor id (`evfuse detect`: the frame index as sequence).
struct FrameHeader {
  Timestamp stamp{};
  std::uint64_t seq = 0;
  std::uint32_t sensor_id = 0;
};

/// @brief One image's detections as published: the image's header, the SourceMask bit, the
/// detections by descending score (boxes in the image's pixels).
struct DetectionResult {
  FrameHeader frame;
  std::uint32_t source = 0;
  std::vector<Detection> detections;
};

/// @brief Images taken from the reader together, oldest first (the service: one DDS take on
/// loan; tests: a vector). Only the newest one is copied.
class FrameBatch {
 public:
  virtual ~FrameBatch() = default;
  /// @brief Number of images taken.
  virtual std::size_t size() const = 0;
  /// @brief Header of image i, as read (to be trusted only when still_valid(i)).
  virtual FrameHeader header(std::size_t i) const = 0;
  /// @brief Deep copy of image i (BGR8 -> CV_8UC3, MONO8 -> CV_8UC1) into `out`; false when it
  /// cannot be used (another encoding, inconsistent sizes).
  virtual bool copy(std::size_t i, cv::Mat& out) = 0;
  /// @brief False when the writer overwrote image i while it was read (data sharing).
  virtual bool still_valid(std::size_t i) = 0;
};

/// @brief What take_newest() did with one batch.
struct TakeResult {
  std::optional<FrameHeader> frame;     ///< The image to run on; nullopt: none usable.
  bool rejected = false;                ///< The newest image could not be used (copy() false).
  std::size_t stale = 0;                ///< Older images of the batch, dropped unprocessed.
  std::size_t overwritten = 0;          ///< Images of the batch overwritten while read.
  std::vector<std::uint64_t> sequence;  ///< Sequence numbers of the images with a valid
                                        ///< header, oldest first (for gap tracking).
};

/// @brief Percentiles of one stage over the window, ms.
struct StageStats {
  double p50_ms = 0;
  double p99_ms = 0;
  double mean_ms = 0;  ///< Over the whole run.
};

/// @brief Counters since the core was made.
struct CoreCounts {
  std::uint64_t received = 0;     ///< Images taken with a valid header (stale ones included).
  std::uint64_t processed = 0;    ///< Images the backend ran on successfully.
  std::uint64_t stale = 0;        ///< Images dropped because a newer one was waiting.
  std::uint64_t overwritten = 0;  ///< Images overwritten while read.
  std::uint64_t rejected = 0;     ///< Newest images that could not be used.
  std::uint64_t errors = 0;       ///< Backend failures (an exception from the forward pass).
  std::uint64_t detections = 0;   ///< Detections returned in total.
  std::uint64_t truncated = 0;    ///< Detections beyond kMaxDetections, dropped.
};

/// @brief The core. Not thread-safe: one thread takes and detects.
class DetectorCore {
 public:
  /// @brief `source` = SourceMask bit of the lists; `window` = frames in the percentiles (>= 1).
  DetectorCore(std::unique_ptr<detect::Backend> backend, std::uint32_t source, std::size_t window);

  /// @brief Newest-frame rule: the newest image of `batch` is copied into `frame` and returned;
  /// every older one is dropped (stale, unless overwritten). Nothing is queued. An image
  /// overwritten while read, or one whose check is not kOk, yields no frame.
  TakeResult take_newest(FrameBatch& batch, cv::Mat& frame);

  /// @brief Runs the backend on `image` (CV_8UC3 BGR or CV_8UC1); the list carries `header` and
  /// the source bit, at most kMaxDetections detections by descending score. An exception of the
  /// backend is an error (counted) naming the cause.
  Result<DetectionResult> detect(const cv::Mat& image, const FrameHeader& header);

  const CoreCounts& counts() const { return counts_; }
  /// @brief Forward pass (or clustering) times.
  StageStats inference() const { return inference_.stats(); }
  /// @brief Letterbox (or thresholding) times.
  StageStats letterbox() const { return letterbox_.stats(); }
  /// @brief Decode + NMS (or box) times.
  StageStats decode() const { return decode_.stats(); }
  /// @brief "frames= inference_p50_ms= inference_p99_ms= letterbox_p50_ms= decode_p50_ms=
  /// detections= stale= model=" (<= 255 characters; model = the model file name or "cluster").
  std::string health_detail() const;
  /// @brief The backend (class names, description).
  const detect::Backend& backend() const { return *backend_; }
  /// @brief The model token of the health detail.
  const std::string& model_name() const { return model_; }

 private:
  /// @brief Stage times: the newest `window` values (ring) and the run's sum.
  class Window {
   public:
    explicit Window(std::size_t size) : size_(size) {}
    void add(double ms);
    StageStats stats() const;

   private:
    std::size_t size_;
    std::vector<double> values_;
    std::size_t next_ = 0;
    double sum_ = 0;
    std::uint64_t count_ = 0;
  };

  std::unique_ptr<detect::Backend> backend_;
  std::uint32_t source_;
  std::string model_;
  Window inference_, letterbox_, decode_;
  CoreCounts counts_;
};

}  // namespace evfuse::detector
