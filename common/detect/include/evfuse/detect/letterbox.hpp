#pragma once
/// @file
/// @brief YOLOv7's letterbox (keep the aspect ratio, pad with grey 114 to the network size) and
/// its inverse: boxes in network pixels back to source pixels.

#include <opencv2/core.hpp>

#include "evfuse/core/detection.hpp"

namespace evfuse::detect {

/// @brief Where the source image landed inside the network input.
struct LetterboxGeometry {
  cv::Size source;   ///< Source image size, px.
  cv::Size net;      ///< Network input size (width, height), px.
  double scale = 1;  ///< r = min(net.w / src.w, net.h / src.h) (also > 1: YOLOv7 scales up).
  cv::Size resized;  ///< (round(src.w * r), round(src.h * r)).
  int left = 0;  ///< Columns of padding on the left: round(dw - 0.1), dw = (net.w - resized.w) / 2.
  int top = 0;   ///< Rows of padding on top: round(dh - 0.1).

  /// @brief Maps a box in network pixels to source pixels ((x - left) / r, (y - top) / r),
  /// clipped to the source image.
  Box to_source(const Box& net_box) const;
  /// @brief Maps a box in source pixels into network pixels (the inverse, not clipped).
  Box to_net(const Box& source_box) const;
};

/// @brief The geometry of letterboxing `source` into `net` (see LetterboxGeometry).
LetterboxGeometry letterbox_geometry(cv::Size source, cv::Size net);

/// @brief Letterboxes an 8-bit image (CV_8UC3 BGR, or CV_8UC1 grey, replicated to 3 channels)
/// exactly as YOLOv7 does: cv::resize INTER_LINEAR to `resized` (skipped when equal), border
/// value (114, 114, 114), BGR -> RGB, / 255, into `blob` (CV_32F, 1 x 3 x net.h x net.w, NCHW).
/// `scratch` keeps buffers between calls. Returns the geometry.
LetterboxGeometry letterbox(const cv::Mat& image, cv::Size net, cv::Mat& blob, cv::Mat& scratch);

}  // namespace evfuse::detect
