#include "conversion.hpp"

#include <cstring>

#include "evfuse/core/checksum.hpp"
#include "evfuse/vision/motion.hpp"

namespace evfuse::motion {

ImageCheck from_msg(const msg::Image& image, cv::Size expected, cv::Mat& gray) {
  int channels = 0;
  if (image.encoding() == EVFUSE_ENCODING_MONO8) {
    channels = 1;
  } else if (image.encoding() == EVFUSE_ENCODING_BGR8) {
    channels = 3;
  } else {
    return ImageCheck::kBadEncoding;
  }
  if (static_cast<int>(image.width()) != expected.width ||
      static_cast<int>(image.height()) != expected.height) {
    return ImageCheck::kBadSize;
  }
  const std::uint64_t row = static_cast<std::uint64_t>(image.width()) * channels;
  const std::uint64_t needed =
      image.height() == 0 ? 0
                          : static_cast<std::uint64_t>(image.step()) * (image.height() - 1) + row;
  if (image.step() < row || image.data_size() > EVFUSE_IMAGE_MAX_BYTES ||
      image.data_size() < needed) {
    return ImageCheck::kMalformed;
  }
  const cv::Mat view(expected, channels == 1 ? CV_8UC1 : CV_8UC3,
                     const_cast<std::uint8_t*>(image.data().data()), image.step());
  vision::to_gray(view, gray);
  return ImageCheck::kOk;
}

void to_msg(const cv::Mat& mask, const ImageOrigin& origin, std::uint64_t seq,
            std::uint32_t sensor_id, msg::Image& out) {
  out.header().stamp_ns(to_wire_ns(origin.stamp));
  out.header().seq(seq);
  out.header().sensor_id(sensor_id);
  out.header().reserved(0);
  out.sensor_t_us(0);
  out.width(static_cast<std::uint32_t>(mask.cols));
  out.height(static_cast<std::uint32_t>(mask.rows));
  out.step(static_cast<std::uint32_t>(mask.cols));
  out.encoding(EVFUSE_ENCODING_MONO8);
  out.data_size(static_cast<std::uint32_t>(mask.total()));
  out.source_frame_id(origin.source_frame_id);
  std::uint8_t* dst = out.data().data();
  for (int r = 0; r < mask.rows; ++r) {
    std::memcpy(dst + static_cast<std::size_t>(r) * mask.cols, mask.ptr(r),
                static_cast<std::size_t>(mask.cols));
  }
  out.checksum(checksum64({dst, out.data_size()}));
}

}  // namespace evfuse::motion
