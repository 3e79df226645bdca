#include "conversion.hpp"

#include "evfuse/service/event_packet_msg.hpp"

#include <cstring>

#include "evfuse/core/checksum.hpp"

namespace evfuse::event_frames {

bool from_msg(const msg::EventPacket& packet, std::vector<Event>& out) {
  return service::events_from_msg(packet, out);
}

void to_msg(const cv::Mat& frame, Microseconds sensor_t, Timestamp stamp, std::uint64_t seq,
            std::uint32_t sensor_id, bool signed_surface, msg::Image& out) {
  cv::Mat mono;
  if (frame.type() == CV_8UC1) {
    mono = frame;
  } else {
    frame.convertTo(mono, CV_8UC1, signed_surface ? 127.5 : 255.0, signed_surface ? 127.5 : 0.0);
  }
  out.header().stamp_ns(to_wire_ns(stamp));
  out.header().seq(seq);
  out.header().sensor_id(sensor_id);
  out.header().reserved(0);
  out.sensor_t_us(sensor_t.count());
  out.width(static_cast<std::uint32_t>(mono.cols));
  out.height(static_cast<std::uint32_t>(mono.rows));
  out.step(static_cast<std::uint32_t>(mono.cols));
  out.encoding(EVFUSE_ENCODING_MONO8);
  out.data_size(static_cast<std::uint32_t>(mono.total()));
  out.source_frame_id(0);
  std::uint8_t* dst = out.data().data();
  for (int r = 0; r < mono.rows; ++r) {
    std::memcpy(dst + static_cast<std::size_t>(r) * mono.cols, mono.ptr(r),
                static_cast<std::size_t>(mono.cols));
  }
  out.checksum(checksum64({dst, out.data_size()}));
}

}  // namespace evfuse::event_frames
