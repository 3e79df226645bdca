#pragma once
/// @file
/// @brief evfuse/rgb/image samples -> grey frames; motion masks -> evfuse/rgb/motion samples.

#include <cstdint>

#include <opencv2/core.hpp>

#include "evfuse/core/time.hpp"
#include "evfuse/msg/ImagePubSubTypes.h"

namespace evfuse::motion {

/// @brief Outcome of reading one Image sample.
enum class ImageCheck : std::uint8_t {
  kOk,
  kBadEncoding,  ///< not MONO8 or BGR8
  kBadSize,      ///< width x height differs from the configured input size
  kMalformed,    ///< step or data_size inconsistent with width, height and encoding
};

/// @brief Converts `image` (MONO8 or BGR8, `expected` size) to grey into `gray`, which owns its
/// pixels (BGR8: cv::COLOR_BGR2GRAY, as vision::to_gray). `gray` is untouched unless kOk.
ImageCheck from_msg(const msg::Image& image, cv::Size expected, cv::Mat& gray);

/// @brief What a mask inherits from its source image, so consumers can pair the two.
struct ImageOrigin {
  Timestamp stamp{};                  ///< the image's header.stamp_ns
  std::uint32_t source_frame_id = 0;  ///< the image's source_frame_id
};

/// @brief Fills a (loaned) Image with a CV_8UC1 mask as MONO8: header {origin.stamp, seq,
/// sensor_id}, origin.source_frame_id, sensor_t_us = 0, and checksum64 of the pixels.
void to_msg(const cv::Mat& mask, const ImageOrigin& origin, std::uint64_t seq,
            std::uint32_t sensor_id, msg::Image& out);

}  // namespace evfuse::motion
