#include "evfuse/wire/image.hpp"

#include <cstring>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "evfuse/core/checksum.hpp"

namespace evfuse::wire {

namespace {

std::optional<Encoding> known_encoding(std::uint32_t e) {
  switch (e) {
    case EVFUSE_ENCODING_MONO8:
      return Encoding::kMono8;
    case EVFUSE_ENCODING_BGR8:
      return Encoding::kBgr8;
    case EVFUSE_ENCODING_BAYER_RG8:
      return Encoding::kBayerRg8;
    default:
      return std::nullopt;
  }
}

std::uint32_t to_wire(Encoding e) {
  switch (e) {
    case Encoding::kBgr8:
      return EVFUSE_ENCODING_BGR8;
    case Encoding::kBayerRg8:
      return EVFUSE_ENCODING_BAYER_RG8;
    default:
      return EVFUSE_ENCODING_MONO8;
  }
}

/// The layout fields, each read once: a data-sharing writer may reuse the sample while it is read,
/// so the values checked must be the values used.
struct Layout {
  std::uint32_t encoding, width, height, step, data_size;
};

Layout layout_of(const msg::Image& image) {
  return {image.encoding(), image.width(), image.height(), image.step(), image.data_size()};
}

ImageCheck check(const Layout& l) {
  const auto e = known_encoding(l.encoding);
  if (!e) return ImageCheck::kBadEncoding;
  if (l.width == 0 || l.height == 0) return ImageCheck::kMalformed;
  const std::uint64_t row = std::uint64_t{l.width} * static_cast<std::uint64_t>(channels(*e));
  const std::uint64_t needed = std::uint64_t{l.step} * (l.height - 1) + row;
  if (l.step < row || l.data_size > EVFUSE_IMAGE_MAX_BYTES || l.data_size < needed) {
    return ImageCheck::kMalformed;
  }
  return ImageCheck::kOk;
}

}  // namespace

int channels(Encoding e) { return e == Encoding::kBgr8 ? 3 : 1; }

const char* describe(ImageCheck c) {
  switch (c) {
    case ImageCheck::kBadEncoding:
      return "encoding is not MONO8, BGR8 or BAYER_RG8";
    case ImageCheck::kBadSize:
      return "size differs from the configured size";
    case ImageCheck::kMalformed:
      return "zero size, or step/data_size inconsistent with the size";
    default:
      return "ok";
  }
}

ImageCheck check(const msg::Image& image) { return check(layout_of(image)); }

Encoding encoding_of(const msg::Image& image) {
  return known_encoding(image.encoding()).value_or(Encoding::kMono8);
}

ImageMeta meta_of(const msg::Image& image) {
  return {from_msg(image.header()), Microseconds(image.sensor_t_us()), image.source_frame_id()};
}

ImageCheck view(const msg::Image& image, cv::Mat& out) {
  const Layout l = layout_of(image);
  const ImageCheck c = check(l);
  if (c != ImageCheck::kOk) return c;
  const int type = channels(*known_encoding(l.encoding)) == 3 ? CV_8UC3 : CV_8UC1;
  out = cv::Mat(static_cast<int>(l.height), static_cast<int>(l.width), type,
                const_cast<std::uint8_t*>(image.data().data()), l.step);
  return c;
}

ImageCheck from_msg(const msg::Image& image, cv::Mat& out) {
  cv::Mat v;
  const ImageCheck c = view(image, v);
  if (c == ImageCheck::kOk) v.copyTo(out);
  return c;
}

ImageCheck gray_from_msg(const msg::Image& image, cv::Size expected, cv::Mat& gray) {
  const auto e = known_encoding(image.encoding());
  if (!e || *e == Encoding::kBayerRg8) return ImageCheck::kBadEncoding;
  if (static_cast<int>(image.width()) != expected.width ||
      static_cast<int>(image.height()) != expected.height) {
    return ImageCheck::kBadSize;
  }
  cv::Mat v;
  const ImageCheck c = view(image, v);
  if (c != ImageCheck::kOk) return c;
  if (v.size() != expected) return ImageCheck::kBadSize;  // rewritten since the size was read
  if (v.channels() == 3) {
    cv::cvtColor(v, gray, cv::COLOR_BGR2GRAY);
  } else {
    v.copyTo(gray);
  }
  return c;
}

std::uint64_t checksum_of(const msg::Image& image) { return image.checksum(); }

void to_msg(const cv::Mat& image, const ImageMeta& meta, msg::Image& out) {
  const int ch = image.channels();
  cv::Mat dst = image_target(out, image.size(), ch);
  image.copyTo(dst);
  out.sensor_t_us(meta.sensor_t.count());
  finish(meta, true, out);
}

cv::Mat image_target(msg::Image& out, cv::Size size, int channels) {
  const auto step = static_cast<std::uint32_t>(size.width * channels);
  out.width(static_cast<std::uint32_t>(size.width));
  out.height(static_cast<std::uint32_t>(size.height));
  out.step(step);
  out.encoding(to_wire(channels == 3 ? Encoding::kBgr8 : Encoding::kMono8));
  out.data_size(step * static_cast<std::uint32_t>(size.height));
  out.sensor_t_us(0);
  return {size, CV_8UC(channels), out.data().data()};
}

void finish(const ImageMeta& meta, bool checksum, msg::Image& out) {
  to_msg(meta.meta, out.header());
  out.source_frame_id(meta.source_frame_id);
  out.checksum(checksum ? checksum64({out.data().data(), out.data_size()}) : 0);
}

}  // namespace evfuse::wire
