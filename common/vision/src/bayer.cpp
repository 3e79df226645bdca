#include "evfuse/vision/bayer.hpp"

#include <array>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace evfuse::vision {

namespace {

struct FormatInfo {
  PixelFormat format;
  std::string_view name;
  int bytes;
  int code;  // cv::cvtColor code to BGR, -1 = copy
};

// OpenCV names a Bayer pattern by the second row's second and third pixels, so PFNC BayerRG8
// (R G / G B) is OpenCV's BayerBG layout.
constexpr std::array<FormatInfo, 7> kFormats{{
    {PixelFormat::kMono8, "Mono8", 1, -1},
    {PixelFormat::kBayerRG8, "BayerRG8", 1, cv::COLOR_BayerBG2BGR},
    {PixelFormat::kBayerGR8, "BayerGR8", 1, cv::COLOR_BayerGB2BGR},
    {PixelFormat::kBayerGB8, "BayerGB8", 1, cv::COLOR_BayerGR2BGR},
    {PixelFormat::kBayerBG8, "BayerBG8", 1, cv::COLOR_BayerRG2BGR},
    {PixelFormat::kRGB8, "RGB8", 3, cv::COLOR_RGB2BGR},
    {PixelFormat::kBGR8, "BGR8", 3, -1},
}};

const FormatInfo& info(PixelFormat f) { return kFormats.at(static_cast<std::size_t>(f)); }

}  // namespace

std::optional<PixelFormat> pixel_format_from_name(std::string_view name) {
  for (const auto& f : kFormats) {
    if (f.name == name) return f.format;
  }
  return std::nullopt;
}

std::string_view pixel_format_name(PixelFormat format) { return info(format).name; }

int bytes_per_pixel(PixelFormat format) { return info(format).bytes; }

int output_channels(PixelFormat format) { return format == PixelFormat::kMono8 ? 1 : 3; }

void to_bgr(const cv::Mat& raw, PixelFormat format, cv::Mat& out) {
  const FormatInfo& f = info(format);
  if (raw.type() != CV_8UC(f.bytes)) {
    throw std::invalid_argument("to_bgr: " + std::string(f.name) + " expects CV_8UC" +
                                std::to_string(f.bytes) + " input");
  }
  if (f.code < 0) {
    raw.copyTo(out);
  } else {
    cv::cvtColor(raw, out, f.code);
  }
}

}  // namespace evfuse::vision
