#pragma once
/// @file
/// @brief Configs of every pipeline service for the fault tests, on topics and names of the
/// test process.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "../integration/helpers.hpp"

namespace evfuse::it {

inline const std::string kFaultRecording = EVFUSE_SHARED_DATA_DIR "/events/gen3_640x480.evt2.raw";
inline const std::string kFaultVideo = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";

/// One service: its binary, its config and its instance name.
struct Service {
  std::string binary, name;
  std::filesystem::path config;
};

/// Configs of every service of the matrix, in one folder, on topics of this test process.
struct MatrixSetup {
  TempDir dir;
  std::string events = unique("events"), rgb = unique("rgb");
  std::string tag = std::to_string(getpid());

  std::string common(std::string t, const std::string& service, const std::string& name) {
    t = replace_once(t, "../dds/evfuse_profiles.xml", kProfiles);
    t = replace_once(t, "name: " + service, "name: " + name);
    return replace_once(t, "health_rate_hz: 1.0", "health_rate_hz: 4.0");
  }
  Service write(const std::string& service, const std::string& text, const std::string& name) {
    return {service_binary(service), name, dir.write(name + ".yaml", text)};
  }
  Service event_driver() {
    const std::string name = "fm-driver-" + tag;
    std::string d = common(read_text(kConfigDir + "/event_driver.yaml"), "event_driver", name);
    d = replace_once(d, "../../../shared/data/events/gen3_640x480.evt2.raw", kFaultRecording);
    d = replace_once(d, "evfuse/events/packets", events);
    d = replace_once(d, "evfuse/events/triggers", unique("triggers"));
    d = replace_once(d, "loop: false", "loop: true");
    return write("event_driver", d, name);
  }
  Service event_frames() {
    const std::string name = "fm-frames-" + tag;
    std::string f = common(read_text(kConfigDir + "/event_frames.yaml"), "event_frames", name);
    f = replace_once(f, "evfuse/events/packets", events);
    f = replace_once(f, "calibration_topic: evfuse/calibration/extrinsic",
                     "calibration_topic: \"\"");
    f = replace_once(f, "evfuse/events/frame", unique("frame"));
    return write("event_frames", f, name);
  }
  Service calibration() {
    const std::string name = "fm-calib-" + tag;
    std::string c = common(read_text(kConfigDir + "/calibration.yaml"), "calibration", name);
    c = replace_once(c, "config: calibration_algorithm.yaml",
                     "config: " + kConfigDir + "/calibration_algorithm.yaml");
    c = replace_once(c, "rgb_topic: evfuse/rgb/image", "rgb_topic: " + rgb);
    c = replace_once(c, "events_topic: evfuse/events/packets", "events_topic: " + events);
    c = replace_once(c, "topic: evfuse/calibration/extrinsic", "topic: " + unique("extrinsic"));
    // A 1 s event window (about 170 MB at this recording's 10.6 Mev/s) is full before the RSS
    // baseline is taken.
    c = replace_once(c, "window_s: 4.0", "window_s: 1.0");
    return write("calibration", c, name);
  }
  Service rgb_capture() {
    const std::string name = "fm-rgb-" + tag;
    std::string r = common(read_text(kConfigDir + "/rgb_capture.yaml"), "rgb_capture", name);
    r = replace_once(r, "source: aravis", "source: files");
    r = replace_once(r, "  path: \"\"", "  path: " + kFaultVideo);
    r = replace_once(r, "fps: 0 ", "fps: 50 ");
    r = replace_once(r, "loop: false", "loop: true");
    r = replace_once(r, "topic: evfuse/rgb/image", "topic: " + rgb);
    return write("rgb_capture", r, name);
  }
  Service motion() {
    const std::string name = "fm-motion-" + tag;
    std::string m = common(read_text(kConfigDir + "/motion.yaml"), "motion", name);
    m = replace_once(m, "image_topic: evfuse/rgb/image", "image_topic: " + rgb);
    m = replace_once(m, "mask_topic: evfuse/rgb/motion", "mask_topic: " + unique("mask"));
    m = replace_once(m, "width: 1920", "width: 768");
    m = replace_once(m, "height: 1200", "height: 576");
    return write("motion", m, name);
  }
  Service detector() {
    const std::string name = "fm-detector-" + tag;
    std::string d = common(read_text(kConfigDir + "/detector_rgb.yaml"), "detector_rgb", name);
    d = replace_once(d, "model: ../models/rgb.onnx",
                     "model: " EVFUSE_SOURCE_DIR "/deploy/models/rgb.onnx");
    d = replace_once(d, "image_topic: evfuse/rgb/image", "image_topic: " + rgb);
    d = replace_once(d, "detections_topic: evfuse/detections/rgb",
                     "detections_topic: " + unique("detections"));
    return write("detector", d, name);
  }
  Service health_monitor() {
    const std::string name = "fm-health-" + tag;
    return write("health_monitor",
                 common(read_text(kConfigDir + "/health_monitor.yaml"), "health_monitor", name),
                 name);
  }
};

}  // namespace evfuse::it
