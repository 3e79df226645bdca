#include "evfuse/detect/letterbox.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace evfuse::detect {

namespace {

constexpr std::uint8_t kPad = 114;

/// @brief Python's round() (half to even) of a double, as YOLOv7 computes with it.
int py_round(double v) { return static_cast<int>(std::nearbyint(v)); }

/// @brief u8 -> u8 / 255 in float, as torch's img.float() / 255.0 gives.
const std::array<float, 256>& unit_table() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<float>(i) / 255.0f;
    return t;
  }();
  return table;
}

/// @brief Sets the four padding strips of `canvas` around `inner` to 114.
void fill_padding(cv::Mat& canvas, const cv::Rect& inner) {
  const cv::Scalar pad = cv::Scalar::all(kPad);
  canvas.rowRange(0, inner.y).setTo(pad);
  canvas.rowRange(inner.y + inner.height, canvas.rows).setTo(pad);
  cv::Mat band = canvas.rowRange(inner.y, inner.y + inner.height);
  band.colRange(0, inner.x).setTo(pad);
  band.colRange(inner.x + inner.width, canvas.cols).setTo(pad);
}

/// @brief HWC uint8 (1 or 3 channels, BGR) -> planar float RGB / 255 (grey replicated).
void to_planar_rgb(const cv::Mat& canvas, cv::Mat& blob) {
  const int h = canvas.rows;
  const int w = canvas.cols;
  const int sizes[] = {1, 3, h, w};
  blob.create(4, sizes, CV_32F);
  const std::size_t plane = static_cast<std::size_t>(h) * static_cast<std::size_t>(w);
  float* r = blob.ptr<float>();
  float* g = r + plane;
  float* b = g + plane;
  const auto& lut = unit_table();
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* p = canvas.ptr<std::uint8_t>(y);
    const std::size_t o = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    if (canvas.channels() == 3) {
      for (int x = 0; x < w; ++x, p += 3) {
        b[o + x] = lut[p[0]];
        g[o + x] = lut[p[1]];
        r[o + x] = lut[p[2]];
      }
    } else {
      for (int x = 0; x < w; ++x) b[o + x] = g[o + x] = r[o + x] = lut[p[x]];
    }
  }
}

}  // namespace

Box LetterboxGeometry::to_source(const Box& net_box) const {
  const double x = static_cast<double>(net_box.x) - left;
  const double y = static_cast<double>(net_box.y) - top;
  const double x1 = std::clamp(x / scale, 0.0, static_cast<double>(source.width));
  const double y1 = std::clamp(y / scale, 0.0, static_cast<double>(source.height));
  const double x2 = std::clamp((x + net_box.width) / scale, 0.0, static_cast<double>(source.width));
  const double y2 =
      std::clamp((y + net_box.height) / scale, 0.0, static_cast<double>(source.height));
  return {static_cast<float>(x1), static_cast<float>(y1), static_cast<float>(x2 - x1),
          static_cast<float>(y2 - y1)};
}

Box LetterboxGeometry::to_net(const Box& source_box) const {
  return {static_cast<float>(source_box.x * scale + left),
          static_cast<float>(source_box.y * scale + top),
          static_cast<float>(source_box.width * scale),
          static_cast<float>(source_box.height * scale)};
}

LetterboxGeometry letterbox_geometry(cv::Size source, cv::Size net) {
  if (source.width <= 0 || source.height <= 0 || net.width <= 0 || net.height <= 0) {
    throw std::invalid_argument("letterbox: empty source or network size");
  }
  LetterboxGeometry g;
  g.source = source;
  g.net = net;
  g.scale = std::min(static_cast<double>(net.height) / source.height,
                     static_cast<double>(net.width) / source.width);
  g.resized = {py_round(source.width * g.scale), py_round(source.height * g.scale)};
  const double dw = (net.width - g.resized.width) / 2.0;
  const double dh = (net.height - g.resized.height) / 2.0;
  g.left = py_round(dw - 0.1);
  g.top = py_round(dh - 0.1);
  return g;
}

LetterboxGeometry letterbox(const cv::Mat& image, cv::Size net, cv::Mat& blob, cv::Mat& scratch) {
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throw std::invalid_argument("letterbox: expected an 8-bit image with 1 or 3 channels");
  }
  const LetterboxGeometry g = letterbox_geometry(image.size(), net);
  scratch.create(net, image.type());
  const cv::Rect inner(g.left, g.top, g.resized.width, g.resized.height);
  fill_padding(scratch, inner);
  cv::Mat roi = scratch(inner);
  if (g.resized == image.size()) {
    image.copyTo(roi);
  } else {
    cv::resize(image, roi, g.resized, 0, 0, cv::INTER_LINEAR);
  }
  to_planar_rgb(scratch, blob);
  return g;
}

}  // namespace evfuse::detect
