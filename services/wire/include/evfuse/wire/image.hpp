#pragma once
/// @file
/// @brief Image samples (evfuse/rgb/image, evfuse/events/frame, evfuse/rgb/motion,
/// evfuse/fusion/blended) <-> OpenCV matrices, with one validation rule for every reader.

#include <cstdint>

#include <opencv2/core.hpp>

#include "evfuse/core/time.hpp"
#include "evfuse/msg/ImagePubSubTypes.h"
#include "evfuse/wire/header.hpp"

namespace evfuse::wire {

/// @brief Pixel layouts an image sample can carry.
enum class Encoding : std::uint8_t { kMono8, kBgr8, kBayerRg8 };

/// @brief What an image sample says besides its pixels.
struct ImageMeta {
  Meta meta;
  Microseconds sensor_t{0};           ///< event frames: sensor time of the frame; else 0
  std::uint32_t source_frame_id = 0;  ///< camera frame (block) id, 0 if none
};

/// @brief Outcome of reading one image sample.
enum class ImageCheck : std::uint8_t {
  kOk,
  kBadEncoding,  ///< not one of Encoding
  kBadSize,      ///< width x height differs from what the reader expects
  kMalformed,    ///< zero size, step or data_size inconsistent with width, height and encoding
};

/// @brief Channels of one pixel (3 for BGR8, else 1).
int channels(Encoding e);
/// @brief "ok", or what is wrong, for logs.
const char* describe(ImageCheck c);

/// @brief The rule: a known encoding, width and height > 0, step >= width x channels, and
/// step x (height - 1) + width x channels <= data_size <= kImageMaxBytes.
ImageCheck check(const msg::Image& image);
/// @brief The sample's encoding; valid when check() is kOk.
Encoding encoding_of(const msg::Image& image);
/// @brief Header, sensor time and source frame id.
ImageMeta meta_of(const msg::Image& image);
/// @brief The checksum64 the writer stored over the pixels (0 when it computed none).
std::uint64_t checksum_of(const msg::Image& image);

/// @brief A matrix over the sample's pixels (no copy: valid while the sample is), CV_8UC3 for
/// BGR8 and CV_8UC1 otherwise; `out` is untouched unless kOk.
ImageCheck view(const msg::Image& image, cv::Mat& out);
/// @brief As view(), then a deep copy into `out`.
ImageCheck from_msg(const msg::Image& image, cv::Mat& out);

/// @brief Converts a MONO8 or BGR8 sample of the `expected` size to grey (BGR8:
/// cv::COLOR_BGR2GRAY) into `gray`, which owns its pixels; kBadEncoding for other encodings,
/// kBadSize for another size. `gray` is untouched unless kOk.
ImageCheck gray_from_msg(const msg::Image& image, cv::Size expected, cv::Mat& gray);

/// @brief Fills an image sample from a CV_8UC1 (MONO8) or CV_8UC3 (BGR8) matrix, rows packed
/// (step = width x channels), with checksum64 of the pixels. The matrix must fit kImageMaxBytes.
void to_msg(const cv::Mat& image, const ImageMeta& meta, msg::Image& out);

/// @brief For writers that produce pixels in place: sets the geometry fields of `out` (BGR8 for
/// 3 channels, MONO8 for 1; sensor_t_us = 0) and returns a matrix over `out`'s data. `size` must
/// fit kImageMaxBytes.
cv::Mat image_target(msg::Image& out, cv::Size size, int channels);
/// @brief Completes an image_target() sample: header, ids, and the checksum when `checksum`
/// (else 0).
void finish(const ImageMeta& meta, bool checksum, msg::Image& out);

}  // namespace evfuse::wire
