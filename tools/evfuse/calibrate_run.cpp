#include "calibrate_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>

#include "evfuse/io/reader.hpp"
#include "evfuse/vision/frame_source.hpp"

namespace evfuse::cli {

namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::filesystem::path default_calibration_config() {
  if (std::filesystem::exists(EVFUSE_INSTALLED_CONFIG_DIR "/calibration_algorithm.yaml")) {
    return EVFUSE_INSTALLED_CONFIG_DIR "/calibration_algorithm.yaml";
  }
  return EVFUSE_SOURCE_CONFIG_DIR "/calibration_algorithm.yaml";
}

Result<calib::CalibrationParams> load_calibration_params(const CalibrateInputs& in) {
  const std::filesystem::path file =
      in.config.empty() ? default_calibration_config() : std::filesystem::path(in.config);
  auto cfg = config::load<calib::CalibrationConfig>(file);
  if (!cfg) return cfg.error();
  calib::CalibrationParams p = cfg->params;
  if (!in.model.empty()) {
    const auto m = geometry::parse_transform_model(in.model);
    if (!m) return Error{"--model '" + in.model + "': expected affine or homography"};
    p.model = *m;
  }
  if (in.mode == "single-object") p.clusters.mode = calib::MatchMode::kSingleObject;
  if (in.mode == "clusters") p.clusters.mode = calib::MatchMode::kClusters;
  if (in.clusters == "S1") {
    p.clusters.event = {150, 2};
    p.clusters.rgb = {150, 2};
  } else if (in.clusters == "S2") {
    p.clusters.event = {70, 2};
    p.clusters.rgb = {40, 2};
  }
  if (in.max_pairs >= 0) p.max_pairs = in.max_pairs;
  if (in.refine == "on") p.photometric.enabled = true;
  if (in.refine == "off") p.photometric.enabled = false;
  const auto issues = p.validate();
  if (!issues.empty()) {
    return Error{file.string() + " (with the options): key '" + issues.front().key +
                 "': " + issues.front().message};
  }
  return p;
}

Result<std::vector<Event>> read_all_events(const std::filesystem::path& path, SensorSize& size) {
  io::EventFileReader reader;
  if (Status s = reader.open(path); !s) return s.error();
  std::vector<Event> events;
  std::vector<TriggerEvent> triggers;
  for (;;) {
    auto n = reader.read_next(events, triggers, 4 << 20);
    if (!n) return n.error();
    if (n.value() == 0) break;
  }
  size = reader.geometry();
  if (size.width == 0 || size.height == 0) {
    std::uint16_t w = 0, h = 0;
    for (const auto& e : events) {
      w = std::max<std::uint16_t>(w, e.x + 1);
      h = std::max<std::uint16_t>(h, e.y + 1);
    }
    size = {w, h};
  }
  if (!std::is_sorted(events.begin(), events.end(),
                      [](const Event& a, const Event& b) { return a.t < b.t; })) {
    std::stable_sort(events.begin(), events.end(),
                     [](const Event& a, const Event& b) { return a.t < b.t; });
  }
  return events;
}

Result<CalibrateRun> run_calibration(const CalibrateInputs& in,
                                     const calib::CalibrationParams& params) {
  const auto t0 = std::chrono::steady_clock::now();
  CalibrateRun run;
  SensorSize sensor{};
  auto events = read_all_events(in.events, sensor);
  if (!events) return Error{"--events '" + in.events + "': " + events.error().message};
  run.events = events->size();
  run.seconds_read_events = since(t0);
  if (sensor.width == 0 || sensor.height == 0) {
    return Error{"--events '" + in.events + "': no sensor size in the header and no events"};
  }
  run.event_size = {sensor.width, sensor.height};
  vision::FrameSourceParams fp;
  fp.path = in.rgb;
  fp.timestamps_csv = in.rgb_timestamps;
  fp.fps = in.rgb_fps;
  auto source = vision::open_frame_source(fp);
  if (!source) return Error{"--rgb '" + in.rgb + "': " + source.error().message};
  std::size_t expected = source.value()->size();
  if (in.frames > 0) expected = std::min<std::size_t>(expected, in.frames);
  calib::CalibrationPipeline pipeline(params, sensor, expected);
  pipeline.set_events(events.value());
  vision::RecordedFrame frame;
  std::size_t n = 0;
  while ((in.frames <= 0 || n < static_cast<std::size_t>(in.frames)) &&
         source.value()->next(frame)) {
    run.rgb_size = frame.image.size();
    pipeline.add_frame(frame.image, frame.t);
    ++n;
    if (!in.quiet && n % 25 == 0) {
      std::cerr << "calibrate: " << n << "/" << expected << " frames" << std::endl;
    }
  }
  if (!in.quiet) std::cerr << "calibrate: " << n << " frames read, solving" << std::endl;
  run.result = pipeline.finish();
  run.seconds_total = since(t0);
  return run;
}

Result<nlohmann::json> evaluate_against(const std::filesystem::path& gt,
                                        const calib::Mat3& estimate, cv::Size event_size) {
  auto points = calib::is_points_yaml(gt);
  if (!points) return points.error();
  if (points.value()) {
    auto pp = calib::read_points_yaml(gt);
    if (!pp) return pp.error();
    if (pp->empty()) return Error{gt.string() + ": key 'points': the list is empty"};
    double s2 = 0, mx = 0, mean = 0;
    for (const auto& p : pp.value()) {
      const double e = calib::transfer_error(estimate, p);
      s2 += e * e;
      mean += e;
      mx = std::max(mx, e);
    }
    const auto n = static_cast<double>(pp->size());
    return nlohmann::json{{"kind", "points"},
                          {"points", pp->size()},
                          {"rms_px", std::sqrt(s2 / n)},
                          {"mean_px", mean / n},
                          {"max_px", mx}};
  }
  auto t = calib::read_transform_yaml(gt);
  if (!t) return t.error();
  const auto d = calib::compare_transforms(estimate, t.value(), event_size);
  return nlohmann::json{{"kind", "transform"},
                        {"grid_points", d.points},
                        {"mean_px", d.mean_px},
                        {"max_px", d.max_px},
                        {"rms_px", d.rms_px}};
}

}  // namespace evfuse::cli
