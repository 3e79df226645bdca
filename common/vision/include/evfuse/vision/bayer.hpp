#pragma once
/// @file
/// @brief Camera pixel formats (GenICam PFNC names) and their conversion to BGR8 with OpenCV.

#include <cstddef>
#include <optional>
#include <string_view>

#include <opencv2/core.hpp>

namespace evfuse::vision {

/// @brief The raw formats the RGB capture accepts. Bayer names give the colours of the first
/// row's first two pixels (PFNC), e.g. BayerRG8 = R G / G B.
enum class PixelFormat : std::uint8_t {
  kMono8,
  kBayerRG8,
  kBayerGR8,
  kBayerGB8,
  kBayerBG8,
  kRGB8,
  kBGR8
};

/// @brief PFNC name ("BayerRG8") -> format; nullopt for names evfuse does not convert.
std::optional<PixelFormat> pixel_format_from_name(std::string_view name);
/// @brief PFNC name of a format.
std::string_view pixel_format_name(PixelFormat format);
/// @brief Bytes per pixel of the raw format (1 or 3).
int bytes_per_pixel(PixelFormat format);
/// @brief Number of channels after to_bgr(): 1 for Mono8, else 3.
int output_channels(PixelFormat format);

/// @brief Converts one raw image (width x height, `bytes_per_pixel` bytes each, rows packed) to
/// BGR8 (Bayer: OpenCV bilinear demosaicing) or, for Mono8, copies it as CV_8UC1.
/// Throws std::invalid_argument when `raw` does not match the format's element type.
void to_bgr(const cv::Mat& raw, PixelFormat format, cv::Mat& out);

}  // namespace evfuse::vision
