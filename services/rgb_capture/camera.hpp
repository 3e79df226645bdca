#pragma once
/// @file
/// @brief One GigE Vision camera through Aravis: opened by address (or serial), configured through
/// the FeatureLayer, streaming into a ring of buffers. Frames are handed out as views into the
/// Aravis buffer, valid until the next grab().

#include <atomic>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "evfuse/core/result.hpp"
#include "evfuse/core/time.hpp"
#include "params.hpp"

typedef struct _ArvCamera ArvCamera;  // NOLINT(modernize-use-using,bugprone-reserved-identifier)
typedef struct _ArvStream ArvStream;  // NOLINT(modernize-use-using,bugprone-reserved-identifier)
typedef struct _ArvBuffer ArvBuffer;  // NOLINT(modernize-use-using,bugprone-reserved-identifier)

namespace evfuse::rgb_capture {

/// @brief A complete frame as the camera delivered it.
struct CameraFrame {
  cv::Mat raw;  ///< View into the Aravis buffer (CV_8UC1 or CV_8UC3).
  vision::PixelFormat format = vision::PixelFormat::kMono8;
  Nanoseconds device_time{};   ///< Camera timestamp (its own clock).
  Timestamp arrival{};         ///< Host time the frame's first packet arrived (common clock).
  std::uint64_t frame_id = 0;  ///< GVSP block id.
};

/// @brief What one grab() produced.
enum class GrabStatus : std::uint8_t {
  kFrame,       ///< `out` holds a complete frame.
  kTimeout,     ///< Nothing arrived within the timeout.
  kIncomplete,  ///< A frame arrived with missing packets or another error; it was dropped.
  kLost,        ///< The control channel was lost (camera gone or rebooted).
};

/// @brief Stream counters, totals since open().
struct CameraStats {
  std::uint64_t completed = 0;  ///< Aravis: buffers completed
  std::uint64_t failures = 0;   ///< Aravis: buffers failed (incomplete)
  std::uint64_t underruns = 0;  ///< Aravis: frames lost for lack of a free buffer
  std::uint64_t resent = 0;     ///< GVSP packets re-requested and received
  std::uint64_t missing = 0;    ///< GVSP packets never received
};

/// @brief An open, configured, acquiring camera.
class AravisCamera {
 public:
  /// @brief Opens, configures and starts acquisition. Fails with a message naming the camera and
  /// the setting that was refused.
  static Result<std::unique_ptr<AravisCamera>> open(const CameraParams& params);
  ~AravisCamera();
  AravisCamera(const AravisCamera&) = delete;
  AravisCamera& operator=(const AravisCamera&) = delete;

  /// @brief Waits up to `timeout` for the next buffer. Returns the previous buffer to the stream.
  GrabStatus grab(Nanoseconds timeout, CameraFrame& out);
  /// @brief Sends one software trigger (TriggerSoftware).
  Status software_trigger();
  /// @brief Stream counters.
  CameraStats stats() const;
  /// @brief "vendor model serial at address".
  const std::string& description() const noexcept { return description_; }
  /// @brief The feature names used for the settings, e.g. "AcquisitionFrameRate=50 ...".
  const std::string& applied() const noexcept { return applied_; }

 private:
  AravisCamera() = default;
  Status configure(const CameraParams& p);
  Status start(const CameraParams& p);
  void release_held();

  ArvCamera* camera_ = nullptr;
  ArvStream* stream_ = nullptr;
  ArvBuffer* held_ = nullptr;
  std::atomic<bool> control_lost_{false};
  unsigned long lost_handler_ = 0;
  std::string description_;
  std::string applied_;
};

}  // namespace evfuse::rgb_capture
