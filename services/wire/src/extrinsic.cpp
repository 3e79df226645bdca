#include "evfuse/wire/extrinsic.hpp"

namespace evfuse::wire {

namespace {

std::uint32_t to_wire(CalibrationQuality q) {
  switch (q) {
    case CalibrationQuality::kCoarse:
      return EVFUSE_CALIB_STATUS_COARSE;
    case CalibrationQuality::kRefined:
      return EVFUSE_CALIB_STATUS_REFINED;
    case CalibrationQuality::kFailed:
      return EVFUSE_CALIB_STATUS_FAILED;
    default:
      return EVFUSE_CALIB_STATUS_NONE;
  }
}

CalibrationQuality from_wire(std::uint32_t s) {
  switch (s) {
    case EVFUSE_CALIB_STATUS_COARSE:
      return CalibrationQuality::kCoarse;
    case EVFUSE_CALIB_STATUS_REFINED:
      return CalibrationQuality::kRefined;
    case EVFUSE_CALIB_STATUS_FAILED:
      return CalibrationQuality::kFailed;
    default:
      return CalibrationQuality::kNone;
  }
}

}  // namespace

void to_msg(const Extrinsic& e, msg::ExtrinsicCalibration& out) {
  to_msg(e.meta, out.header());
  for (std::size_t k = 0; k < 9; ++k) out.transform()[k] = e.transform.matrix().val[k];
  out.reprojection_error_px(e.reprojection_error_px);
  out.status(to_wire(e.quality));
  out.inliers(e.inliers);
  out.event_width(static_cast<std::uint32_t>(e.event_size.width));
  out.event_height(static_cast<std::uint32_t>(e.event_size.height));
  out.rgb_width(static_cast<std::uint32_t>(e.rgb_size.width));
  out.rgb_height(static_cast<std::uint32_t>(e.rgb_size.height));
}

Extrinsic from_msg(const msg::ExtrinsicCalibration& m) {
  Extrinsic e;
  e.meta = from_msg(m.header());
  cv::Matx33d t;
  for (std::size_t k = 0; k < 9; ++k) t.val[k] = m.transform()[k];
  const bool affine = t(2, 0) == 0 && t(2, 1) == 0 && t(2, 2) == 1;
  e.transform = geometry::EventToRgb(
      affine ? geometry::TransformModel::kAffine : geometry::TransformModel::kHomography, t);
  e.reprojection_error_px = m.reprojection_error_px();
  e.quality = from_wire(m.status());
  e.inliers = m.inliers();
  e.event_size = {static_cast<int>(m.event_width()), static_cast<int>(m.event_height())};
  e.rgb_size = {static_cast<int>(m.rgb_width()), static_cast<int>(m.rgb_height())};
  return e;
}

}  // namespace evfuse::wire
