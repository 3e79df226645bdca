#pragma once
/// @file
/// @brief Captured frames -> evfuse/rgb/image samples, written straight into the loaned sample.

#include <opencv2/core.hpp>

#include "evfuse/core/time.hpp"
#include "evfuse/msg/ImagePubSubTypes.h"

namespace evfuse::rgb_capture {

/// @brief What the header of a published frame says.
struct FrameMeta {
  Timestamp stamp{};      ///< Capture time on the common clock.
  std::uint64_t seq = 0;  ///< Publisher's frame count.
  std::uint32_t sensor_id = 0;
  std::uint64_t frame_id = 0;  ///< Camera block id (0 for files).
};

/// @brief Sets the geometry fields of `out` (BGR8 for 3 channels, MONO8 for 1) and returns a
/// matrix whose pixels are `out`'s data, so a conversion can write into the sample directly.
/// `size` must fit EVFUSE_IMAGE_MAX_BYTES.
cv::Mat image_target(msg::Image& out, cv::Size size, int channels);

/// @brief Fills the header and ids; the checksum when `checksum` (else 0).
void finish(const FrameMeta& meta, bool checksum, msg::Image& out);

}  // namespace evfuse::rgb_capture
