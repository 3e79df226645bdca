#include "conversion.hpp"

#include "evfuse/service/event_packet_msg.hpp"

#include <cstring>

namespace evfuse::calibration {

bool from_msg(const msg::EventPacket& packet, std::vector<Event>& out) {
  return service::events_from_msg(packet, out);
}

bool from_msg(const msg::Image& image, cv::Mat& out) {
  int channels = 0;
  if (image.encoding() == EVFUSE_ENCODING_BGR8) channels = 3;
  if (image.encoding() == EVFUSE_ENCODING_MONO8) channels = 1;
  const std::uint64_t row = std::uint64_t{image.width()} * static_cast<std::uint64_t>(channels);
  if (channels == 0 || image.width() == 0 || image.height() == 0 || image.step() < row ||
      std::uint64_t{image.step()} * image.height() > image.data_size() ||
      image.data_size() > EVFUSE_IMAGE_MAX_BYTES) {
    return false;
  }
  out.create(static_cast<int>(image.height()), static_cast<int>(image.width()),
             channels == 3 ? CV_8UC3 : CV_8UC1);
  for (int r = 0; r < out.rows; ++r) {
    std::memcpy(out.ptr(r), image.data().data() + static_cast<std::size_t>(r) * image.step(),
                static_cast<std::size_t>(row));
  }
  return true;
}

void to_msg(const calib::CalibrationResult& r, cv::Size event_size, cv::Size rgb_size,
            const msg::SampleHeader& header, msg::ExtrinsicCalibration& out) {
  out.header(header);
  for (int k = 0; k < 9; ++k) out.transform()[static_cast<std::size_t>(k)] = r.transform.val[k];
  out.reprojection_error_px(r.reprojection_error_px);
  out.status(r.refined ? EVFUSE_CALIB_STATUS_REFINED : EVFUSE_CALIB_STATUS_COARSE);
  out.inliers(static_cast<std::uint32_t>(r.pairs_used));
  out.event_width(static_cast<std::uint32_t>(event_size.width));
  out.event_height(static_cast<std::uint32_t>(event_size.height));
  out.rgb_width(static_cast<std::uint32_t>(rgb_size.width));
  out.rgb_height(static_cast<std::uint32_t>(rgb_size.height));
}

}  // namespace evfuse::calibration
