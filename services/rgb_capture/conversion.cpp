#include "conversion.hpp"

#include "evfuse/core/checksum.hpp"

namespace evfuse::rgb_capture {

cv::Mat image_target(msg::Image& out, cv::Size size, int channels) {
  const auto step = static_cast<std::uint32_t>(size.width * channels);
  out.width(static_cast<std::uint32_t>(size.width));
  out.height(static_cast<std::uint32_t>(size.height));
  out.step(step);
  out.encoding(channels == 3 ? EVFUSE_ENCODING_BGR8 : EVFUSE_ENCODING_MONO8);
  out.data_size(step * static_cast<std::uint32_t>(size.height));
  out.sensor_t_us(0);
  return {size, CV_8UC(channels), out.data().data()};
}

void finish(const FrameMeta& meta, bool checksum, msg::Image& out) {
  out.header().stamp_ns(to_wire_ns(meta.stamp));
  out.header().seq(meta.seq);
  out.header().sensor_id(meta.sensor_id);
  out.header().reserved(0);
  out.source_frame_id(static_cast<std::uint32_t>(meta.frame_id));
  out.checksum(checksum ? checksum64({out.data().data(), out.data_size()}) : 0);
}

}  // namespace evfuse::rgb_capture
