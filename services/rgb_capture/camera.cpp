#include "camera.hpp"

#include <arv.h>

#include <optional>
#include <sstream>

#include "features.hpp"

namespace evfuse::rgb_capture {

namespace {

std::string take_message(GError*& error) {
  std::string m = error != nullptr ? error->message : "unknown error";
  g_clear_error(&error);
  return m;
}

void on_control_lost(ArvDevice* /*device*/, gpointer flag) {
  static_cast<std::atomic<bool>*>(flag)->store(true);
}

/// Largest region at (x, y) within the sensor when width/height are 0.
Status set_region(ArvCamera* cam, const cv::Rect& roi) {
  GError* error = nullptr;
  gint w_min = 0, w_max = 0, h_min = 0, h_max = 0;
  arv_camera_get_width_bounds(cam, &w_min, &w_max, &error);
  if (error == nullptr) arv_camera_get_height_bounds(cam, &h_min, &h_max, &error);
  if (error != nullptr) return Error{"cannot read the sensor size: " + take_message(error)};
  const int w = roi.width > 0 ? roi.width : w_max - roi.x;
  const int h = roi.height > 0 ? roi.height : h_max - roi.y;
  if (static_cast<long>(w) * h * 3 > 6912000) {
    return Error{"region " + std::to_string(w) + "x" + std::to_string(h) +
                 " exceeds 1920 x 1200; set camera.roi"};
  }
  arv_camera_set_region(cam, roi.x, roi.y, w, h, &error);
  if (error != nullptr) {
    return Error{"cannot set the region " + std::to_string(roi.x) + "," + std::to_string(roi.y) +
                 " " + std::to_string(w) + "x" + std::to_string(h) + ": " + take_message(error)};
  }
  return {};
}

Status set_trigger(ArvCamera* cam, const CameraParams& p) {
  GError* error = nullptr;
  if (p.trigger == TriggerMode::kFreeRun) {
    arv_camera_clear_triggers(cam, &error);
  } else {
    const std::string source = p.trigger == TriggerMode::kSoftware ? "Software" : p.trigger_source;
    arv_camera_set_trigger(cam, source.c_str(), &error);
  }
  if (error != nullptr) return Error{"cannot set the trigger: " + take_message(error)};
  return {};
}

std::optional<vision::PixelFormat> from_arv(ArvPixelFormat f) {
  switch (f) {
    case ARV_PIXEL_FORMAT_MONO_8:
      return vision::PixelFormat::kMono8;
    case ARV_PIXEL_FORMAT_BAYER_RG_8:
      return vision::PixelFormat::kBayerRG8;
    case ARV_PIXEL_FORMAT_BAYER_GR_8:
      return vision::PixelFormat::kBayerGR8;
    case ARV_PIXEL_FORMAT_BAYER_GB_8:
      return vision::PixelFormat::kBayerGB8;
    case ARV_PIXEL_FORMAT_BAYER_BG_8:
      return vision::PixelFormat::kBayerBG8;
    case ARV_PIXEL_FORMAT_RGB_8_PACKED:
      return vision::PixelFormat::kRGB8;
    case ARV_PIXEL_FORMAT_BGR_8_PACKED:
      return vision::PixelFormat::kBGR8;
    default:
      return std::nullopt;
  }
}

}  // namespace

Result<std::unique_ptr<AravisCamera>> AravisCamera::open(const CameraParams& p) {
  std::unique_ptr<AravisCamera> c(new AravisCamera());
  const std::string id = p.address.empty() ? p.serial : p.address;
  GError* error = nullptr;
  c->camera_ = arv_camera_new(id.c_str(), &error);
  if (c->camera_ == nullptr) return Error{"camera " + id + " not found: " + take_message(error)};
  const char* serial = arv_camera_get_device_serial_number(c->camera_, nullptr);
  if (!p.serial.empty() && (serial == nullptr || p.serial != serial)) {
    return Error{"camera at " + id + " has serial '" + (serial ? serial : "") + "', expected '" +
                 p.serial + "'"};
  }
  std::ostringstream d;
  d << arv_camera_get_vendor_name(c->camera_, nullptr) << " "
    << arv_camera_get_model_name(c->camera_, nullptr) << " " << (serial ? serial : "?") << " at "
    << id;
  c->description_ = d.str();
  if (Status s = c->configure(p); !s) return Error{c->description_ + ": " + s.error().message};
  if (Status s = c->start(p); !s) return Error{c->description_ + ": " + s.error().message};
  return c;
}

Status AravisCamera::configure(const CameraParams& p) {
  GError* error = nullptr;
  arv_camera_stop_acquisition(camera_, nullptr);
  arv_camera_set_acquisition_mode(camera_, ARV_ACQUISITION_MODE_CONTINUOUS, &error);
  if (error != nullptr) return Error{"cannot set continuous acquisition: " + take_message(error)};
  const std::string format(vision::pixel_format_name(p.pixel_format));
  arv_camera_set_pixel_format_from_string(camera_, format.c_str(), &error);
  if (error != nullptr)
    return Error{"cannot set PixelFormat " + format + ": " + take_message(error)};
  if (Status s = set_region(camera_, p.roi); !s) return s;
  const FeatureLayer f(arv_camera_get_device(camera_));
  for (Status s :
       {f.set_if_present(Setting::kExposureAuto, "Off"),
        f.set_if_present(Setting::kGainAuto, "Off"),
        f.set_if_present(Setting::kFrameRateEnable, "true"),
        f.set_number(Setting::kExposure, p.exposure_us), f.set_number(Setting::kGain, p.gain)}) {
    if (!s) return s;
  }
  if (p.trigger != TriggerMode::kHardware) {
    if (Status s = f.set_number(Setting::kFrameRate, p.frame_rate_hz); !s) return s;
  }
  if (Status s = set_trigger(camera_, p); !s) return s;
  if (arv_camera_is_gv_device(camera_)) {
    if (p.packet_size > 0) {
      if (Status s = f.set_number(Setting::kPacketSize, p.packet_size); !s) return s;
    } else {
      arv_camera_gv_auto_packet_size(camera_, &error);
      if (error != nullptr) return Error{"packet size negotiation failed: " + take_message(error)};
    }
    if (Status s = f.set_number(Setting::kPacketDelay, p.packet_delay_ticks); !s) return s;
  }
  std::ostringstream a;
  for (Setting s :
       {Setting::kFrameRate, Setting::kExposure, Setting::kGain, Setting::kPacketSize}) {
    auto v = f.get_number(s);
    if (v) a << f.name(s) << "=" << *v << " ";
  }
  a << "PixelFormat=" << format;
  applied_ = a.str();
  return {};
}

Status AravisCamera::start(const CameraParams& p) {
  GError* error = nullptr;
  ArvDevice* device = arv_camera_get_device(camera_);
  lost_handler_ =
      g_signal_connect(device, "control-lost", G_CALLBACK(on_control_lost), &control_lost_);
  stream_ = arv_camera_create_stream(camera_, nullptr, nullptr, &error);
  if (stream_ == nullptr) return Error{"cannot open the stream: " + take_message(error)};
  const guint payload = arv_camera_get_payload(camera_, &error);
  if (error != nullptr) return Error{"cannot read the payload size: " + take_message(error)};
  for (int i = 0; i < p.buffers; ++i)
    arv_stream_push_buffer(stream_, arv_buffer_new(payload, nullptr));
  arv_camera_start_acquisition(camera_, &error);
  if (error != nullptr) return Error{"cannot start acquisition: " + take_message(error)};
  return {};
}

void AravisCamera::release_held() {
  if (held_ != nullptr) {
    arv_stream_push_buffer(stream_, held_);
    held_ = nullptr;
  }
}

GrabStatus AravisCamera::grab(Nanoseconds timeout, CameraFrame& out) {
  release_held();
  if (control_lost_.load()) return GrabStatus::kLost;
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(timeout).count();
  ArvBuffer* b = arv_stream_timeout_pop_buffer(stream_, static_cast<guint64>(us));
  if (b == nullptr) return control_lost_.load() ? GrabStatus::kLost : GrabStatus::kTimeout;
  held_ = b;
  const auto format = from_arv(arv_buffer_get_image_pixel_format(b));
  if (arv_buffer_get_status(b) != ARV_BUFFER_STATUS_SUCCESS ||
      arv_buffer_get_payload_type(b) != ARV_BUFFER_PAYLOAD_TYPE_IMAGE || !format) {
    return GrabStatus::kIncomplete;
  }
  const int w = arv_buffer_get_image_width(b);
  const int h = arv_buffer_get_image_height(b);
  std::size_t size = 0;
  const void* data = arv_buffer_get_data(b, &size);
  const int bpp = vision::bytes_per_pixel(*format);
  if (data == nullptr || size < static_cast<std::size_t>(w) * h * bpp)
    return GrabStatus::kIncomplete;
  out.raw = cv::Mat(h, w, CV_8UC(bpp), const_cast<void*>(data));  // NOLINT: read-only use
  out.format = *format;
  out.device_time = Nanoseconds(static_cast<std::int64_t>(arv_buffer_get_timestamp(b)));
  out.arrival =
      Timestamp{Nanoseconds(static_cast<std::int64_t>(arv_buffer_get_system_timestamp(b)))};
  out.frame_id = arv_buffer_get_frame_id(b);
  return GrabStatus::kFrame;
}

Status AravisCamera::software_trigger() {
  GError* error = nullptr;
  arv_camera_software_trigger(camera_, &error);
  if (error != nullptr) return Error{"software trigger failed: " + take_message(error)};
  return {};
}

CameraStats AravisCamera::stats() const {
  CameraStats s;
  if (stream_ == nullptr) return s;
  guint64 completed = 0, failures = 0, underruns = 0;
  arv_stream_get_statistics(stream_, &completed, &failures, &underruns);
  s.completed = completed;
  s.failures = failures;
  s.underruns = underruns;
  if (ARV_IS_GV_STREAM(stream_)) {
    guint64 resent = 0, missing = 0;
    arv_gv_stream_get_statistics(ARV_GV_STREAM(stream_), &resent, &missing);
    s.resent = resent;
    s.missing = missing;
  }
  return s;
}

AravisCamera::~AravisCamera() {
  if (camera_ != nullptr && stream_ != nullptr) arv_camera_stop_acquisition(camera_, nullptr);
  release_held();
  if (stream_ != nullptr) g_object_unref(stream_);
  if (camera_ != nullptr) {
    if (lost_handler_ != 0)
      g_signal_handler_disconnect(arv_camera_get_device(camera_), lost_handler_);
    g_object_unref(camera_);
  }
}

}  // namespace evfuse::rgb_capture
