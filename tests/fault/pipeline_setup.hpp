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
  std::string detections = unique("detections"), aligned = unique("aligned");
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
  Service rgb_capture() { return rgb_capture_at(50); }
  /// 25 fps: the detector as a producer keeps this rate on one core beside a busy loop (50 fps
  /// does not: its inference alone takes 70 % of a core).
  Service rgb_capture_25fps() { return rgb_capture_at(25); }
  Service rgb_capture_at(int fps) {
    const std::string name = "fm-rgb-" + tag;
    std::string r = common(read_text(kConfigDir + "/rgb_capture.yaml"), "rgb_capture", name);
    r = replace_once(r, "source: aravis", "source: files");
    r = replace_once(r, "  path: \"\"", "  path: " + kFaultVideo);
    r = replace_once(r, "fps: 0 ", "fps: " + std::to_string(fps) + " ");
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
                     "detections_topic: " + detections);
    return write("detector", d, name);
  }
  /// event_frames at the stamps of the RGB video's frames, aligned into its 768x576 geometry.
  Service event_frames_at_rgb() {
    const std::string name = "fm-frames-rgb-" + tag;
    std::string f = common(read_text(kConfigDir + "/event_frames.yaml"), "event_frames", name);
    f = replace_once(f, "evfuse/events/packets", events);
    f = replace_once(f, "calibration_topic: evfuse/calibration/extrinsic",
                     "calibration_topic: \"\"");
    f = replace_once(f, "rgb_topic: \"\" ", "rgb_topic: " + rgb + " ");
    f = replace_once(f, "frame_rate_hz: 50 ", "frame_rate_hz: 0 ");
    f = replace_once(f, "  enabled: false\n  rgb_width: 1920", "  enabled: true\n  rgb_width: 768");
    f = replace_once(f, "rgb_height: 1200", "rgb_height: 576");
    f = replace_once(f, "evfuse/events/frame", aligned);
    return write("event_frames", f, name);
  }
  /// Blends the RGB video with event_frames_at_rgb()'s frames.
  Service blend() {
    const std::string name = "fm-blend-" + tag;
    std::string b = common(read_text(kConfigDir + "/blend.yaml"), "blend", name);
    b = replace_once(b, "rgb_topic: evfuse/rgb/image", "rgb_topic: " + rgb);
    b = replace_once(b, "event_frame_topic: evfuse/events/frame", "event_frame_topic: " + aligned);
    b = replace_once(b, "blended_topic: evfuse/fusion/blended",
                     "blended_topic: " + unique("blend"));
    return write("blend", b, name);
  }
  /// Fuses detector()'s lists; the event detections never come (RGB-only objects), no masks.
  Service fusion() {
    const std::string name = "fm-fusion-" + tag;
    std::string u = common(read_text(kConfigDir + "/fusion.yaml"), "fusion", name);
    u = replace_once(u, "rgb_detections_topic: evfuse/detections/rgb",
                     "rgb_detections_topic: " + detections);
    u = replace_once(u, "eb_detections_topic: evfuse/detections/eb",
                     "eb_detections_topic: " + unique("eb"));
    u = replace_once(u, "motion_topic: evfuse/rgb/motion ", "motion_topic: \"\" ");
    u = replace_once(u, "class_map: ../models/", "class_map: " EVFUSE_SOURCE_DIR "/deploy/models/");
    u = replace_once(u, "objects_topic: evfuse/fusion/objects",
                     "objects_topic: " + unique("objects"));
    return write("fusion", u, name);
  }
  /// Records the event packets (a new file per start: the recorder never overwrites).
  Service recorder() {
    const std::string name = "fm-recorder-" + tag;
    std::string r = common(read_text(kConfigDir + "/recorder.yaml"), "recorder", name);
    r = replace_once(r, "topics: []", "topics: [\"" + events + ":EventPacket\"]");
    r = replace_once(r, "path: /var/lib/evfuse/recordings/evfuse.mcap",
                     "path: " + (dir.path / "fm.mcap").string());
    // The queue is memory by design: bounded small here, so the RSS check sees leaks only.
    r = replace_once(r, "queue_bytes: 1073741824", "queue_bytes: 16777216  ");
    return write("recorder", r, name);
  }
  Service health_monitor() {
    const std::string name = "fm-health-" + tag;
    return write("health_monitor",
                 common(read_text(kConfigDir + "/health_monitor.yaml"), "health_monitor", name),
                 name);
  }
};

}  // namespace evfuse::it
