#include "params.hpp"

namespace evfuse::rgb_capture {

namespace {

std::filesystem::path optional_path(const config::Node& n, std::string_view key) {
  return n.get<std::string>(key).empty() ? std::filesystem::path{} : n.get_path(key);
}

CameraParams camera_from_yaml(const config::Node& n) {
  CameraParams c;
  c.address = n.get<std::string>("address");
  c.serial = n.get<std::string>("serial");
  const auto format = n.get<std::string>("pixel_format");
  const auto f = vision::pixel_format_from_name(format);
  if (!f) {
    n.fail("pixel_format",
           "expected Mono8, BayerRG8, BayerGR8, BayerGB8, BayerBG8, RGB8 or BGR8, got '" + format +
               "'");
  }
  c.pixel_format = *f;
  const auto roi = n.get_list<int>("roi");
  if (roi.size() != 4) n.fail("roi", "expected 4 numbers: x y width height");
  c.roi = {roi[0], roi[1], roi[2], roi[3]};
  c.exposure_us = n.get<double>("exposure_us");
  c.gain = n.get<double>("gain");
  c.frame_rate_hz = n.get<double>("frame_rate_hz");
  c.packet_size = n.get<int>("packet_size");
  c.packet_delay_ticks = n.get<int>("packet_delay_ticks");
  const auto trigger = n.get<std::string>("trigger");
  if (trigger == "off") {
    c.trigger = TriggerMode::kFreeRun;
  } else if (trigger == "software") {
    c.trigger = TriggerMode::kSoftware;
  } else if (trigger == "hardware") {
    c.trigger = TriggerMode::kHardware;
  } else {
    n.fail("trigger", "expected off, software or hardware, got '" + trigger + "'");
  }
  c.trigger_source = n.get<std::string>("trigger_source");
  c.buffers = n.get<int>("buffers");
  c.frame_timeout = n.get_seconds("frame_timeout_s");
  c.lost_after = n.get_seconds("lost_after_s");
  c.clock_window = n.get<std::size_t>("clock_window");
  return c;
}

FileParams files_from_yaml(const config::Node& n) {
  FileParams f;
  f.path = optional_path(n, "path");
  f.timestamps_csv = optional_path(n, "timestamps_csv");
  f.fps = n.get<double>("fps");
  f.speed = n.get<double>("speed");
  f.loop = n.get<bool>("loop");
  f.wait_for_subscribers = n.get_seconds("wait_for_subscribers_s");
  f.start_at = Timestamp{n.get_seconds("start_at_unix_s")};
  return f;
}

ReconnectParams reconnect_from_yaml(const config::Node& n) {
  ReconnectParams r;
  const auto missing = n.get<std::string>("on_missing_at_start");
  if (missing != "wait" && missing != "error") {
    n.fail("on_missing_at_start", "expected wait or error, got '" + missing + "'");
  }
  r.wait_at_start = missing == "wait";
  r.initial = n.get_seconds("initial_delay_s");
  r.max = n.get_seconds("max_delay_s");
  return r;
}

double seconds(Nanoseconds d) { return std::chrono::duration<double>(d).count(); }

void validate_camera(const CameraParams& c, config::Issues& issues) {
  if (c.address.empty() && c.serial.empty()) {
    issues.push_back({"camera.address", "expected an IPv4 address or a camera.serial"});
  }
  config::require_range(issues, "camera.roi", std::min(c.roi.x, c.roi.y), 0, 1 << 16);
  config::require_range(issues, "camera.roi", std::min(c.roi.width, c.roi.height), 0, 1 << 16);
  if (static_cast<long>(std::max(c.roi.width, 1)) * std::max(c.roi.height, 1) * 3 > 6912000) {
    issues.push_back(
        {"camera.roi", "expected at most 1920 x 1200 pixels (the Image topic's size)"});
  }
  config::require_range(issues, "camera.exposure_us", c.exposure_us, 1, 1e7);
  config::require_range(issues, "camera.gain", c.gain, 0, 1e4);
  config::require_range(issues, "camera.frame_rate_hz", c.frame_rate_hz, 0.1, 1000);
  if (c.packet_size != 0) {
    config::require_range(issues, "camera.packet_size", c.packet_size, 576, 65000);
  }
  config::require_range(issues, "camera.packet_delay_ticks", c.packet_delay_ticks, 0, 1e9);
  if (c.trigger == TriggerMode::kHardware && c.trigger_source.empty()) {
    issues.push_back({"camera.trigger_source", "expected a trigger input (e.g. Line1)"});
  }
  config::require_range(issues, "camera.buffers", c.buffers, 2, 64);
  config::require_range(issues, "camera.frame_timeout_s", seconds(c.frame_timeout), 0.001, 10);
  config::require_range(issues, "camera.lost_after_s", seconds(c.lost_after),
                        seconds(c.frame_timeout), 60);
  config::require_range(issues, "camera.clock_window", static_cast<double>(c.clock_window), 1,
                        100000);
}

void validate_files(const FileParams& f, config::Issues& issues) {
  if (f.path.empty() || !std::filesystem::exists(f.path)) {
    issues.push_back({"files.path", "expected a video file or an image folder, not found: '" +
                                        f.path.string() + "'"});
  }
  if (!f.timestamps_csv.empty() && !std::filesystem::exists(f.timestamps_csv)) {
    issues.push_back({"files.timestamps_csv", "file not found: " + f.timestamps_csv.string()});
  }
  config::require_range(issues, "files.fps", f.fps, 0, 1000);
  config::require_range(issues, "files.speed", f.speed, 0, 1000);
  config::require_start_time(issues, "files.start_at_unix_s", f.start_at);
  if (f.start_at.time_since_epoch().count() > 0 && !(f.speed > 0)) {
    issues.push_back({"files.start_at_unix_s", "a shared start needs speed > 0"});
  }
  config::require_range(issues, "files.wait_for_subscribers_s", seconds(f.wait_for_subscribers), 0,
                        3600);
}

}  // namespace

Params Params::from_yaml(const config::Node& root) {
  Params p;
  p.service = config::ServiceSection::from_yaml(root.section("service"));
  p.dds = config::DdsSection::from_yaml(root.section("dds"));
  p.source = root.get<std::string>("source");
  p.camera = camera_from_yaml(root.section("camera"));
  p.files = files_from_yaml(root.section("files"));
  p.reconnect = reconnect_from_yaml(root.section("reconnect"));
  const auto out = root.section("output");
  p.output.topic = out.get<std::string>("topic");
  p.output.sensor_id = out.get<std::uint32_t>("sensor_id");
  p.output.undistort = optional_path(out, "undistort");
  p.output.checksum = out.get<bool>("checksum");
  p.output.report_path = out.get_output_path("report_path");
  return p;
}

config::Issues Params::validate() const {
  config::Issues issues;
  service.validate(issues, "service");
  dds.validate(issues, "dds");
  config::require_writable_file(issues, "output.report_path", output.report_path);
  config::require_one_of(issues, "source", source, {"aravis", "files"});
  if (source == "aravis") validate_camera(camera, issues);
  if (source == "files") validate_files(files, issues);
  config::require_range(issues, "reconnect.initial_delay_s", seconds(reconnect.initial), 0.01, 60);
  config::require_range(issues, "reconnect.max_delay_s", seconds(reconnect.max),
                        seconds(reconnect.initial), 600);
  if (!output.undistort.empty() && !std::filesystem::exists(output.undistort)) {
    issues.push_back({"output.undistort", "file not found: " + output.undistort.string()});
  }
  if (output.topic.empty()) issues.push_back({"output.topic", "expected a topic"});
  return issues;
}

}  // namespace evfuse::rgb_capture
