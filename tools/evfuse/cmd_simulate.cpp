#include <cmath>
#include <iostream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "evfuse/sim/simulator.hpp"
#include "size_option.hpp"

namespace evfuse::cli {

namespace {

struct SimulateOptions {
  std::string out;
  double seconds = 4;
  bool seconds_set = false;
  std::uint64_t seed = 1;
  std::string scene = "day";
  std::string rgb_size = "1920x1200";
  double rgb_fps = 50;
  bool rgb_fps_set = false;
  double exposure_ms = 0;
  std::string event_size = "640x480";
  int event_step_us = 1000;
  std::string transform;
  std::string transform_model = "homography";
  int objects = 12;
  int standing = 2;
  int parked = 6;
  double shake = 0;
  std::string shadows = "on";
  std::string wiggle = "on";
  std::string noise = "on";
  double noise_rate = -1;
  double contrast = 0.2;
  double contrast_sigma = 0.03;
  int refractory_us = 200;
  double hot_pixels = 5e-5;
  bool gallery = false;
  std::string from_video;
  bool json = false;
  bool quiet = false;
};

nlohmann::json summary_json(const SimulateOptions& o, const sim::SimSummary& s) {
  std::vector<double> t(s.transform.val, s.transform.val + 9);
  return {{"out", o.out},
          {"files", s.files},
          {"scene", o.from_video.empty() ? o.scene : "video"},
          {"seed", o.seed},
          {"frames", s.frames},
          {"events", s.events.events},
          {"on", s.events.on},
          {"off", s.events.off},
          {"duration_s", s.events.duration_s},
          {"events_per_s", s.events.events_per_s},
          {"on_off_ratio", s.events.on_off_ratio},
          {"flicker_fraction_100hz", s.events.flicker_fraction},
          {"rate_peak_hz", s.events.peak_hz},
          {"objects",
           {{"moving", s.moving_objects},
            {"standing", s.standing_objects},
            {"parked", s.parked_vehicles}}},
          {"labels", {{"rgb_boxes", s.rgb_boxes}, {"eb_boxes", s.eb_boxes}}},
          {"transform", t},
          {"wall_s", s.wall_s}};
}

/// Fills the sensor model and the transform shared by both modes; "" or an error message.
std::string common_settings(const SimulateOptions& o, sim::EventGenerator::Params& sensor,
                            cv::Size& event_size, std::optional<sim::Mat3>& transform,
                            geometry::TransformModel& model) {
  if (!parse_size(o.event_size, event_size))
    return "--event-size '" + o.event_size + "': expected WxH, e.g. 640x480";
  const auto m = geometry::parse_transform_model(o.transform_model);
  if (!m) return "--transform-model '" + o.transform_model + "': expected affine or homography";
  model = *m;
  if (!o.transform.empty()) {
    auto t = geometry::parse_matrix(o.transform);
    if (!t) return "--transform: " + t.error().message;
    transform = *t;
  }
  sensor.contrast_on = sensor.contrast_off = o.contrast;
  sensor.contrast_sigma = o.contrast_sigma;
  sensor.refractory = Microseconds{o.refractory_us};
  sensor.hot_pixel_fraction = o.hot_pixels;
  return {};
}

Result<sim::SimSummary> run_video(const SimulateOptions& o, const sim::Progress& progress) {
  sim::VideoParams p;
  p.video = o.from_video;
  if (std::string e = common_settings(o, p.sensor, p.event_size, p.transform, p.model); !e.empty())
    return Error{e};
  p.seconds = o.seconds_set ? o.seconds : 0;
  p.fps = o.rgb_fps_set ? o.rgb_fps : 0;
  p.noise = o.noise == "on";
  if (o.noise_rate >= 0) p.background_rate_hz = o.noise_rate;
  p.seed = o.seed;
  p.gallery = o.gallery;
  return sim::video_to_events(p, o.out, progress);
}

Result<sim::SimSummary> run_scene(const SimulateOptions& o, const sim::Progress& progress) {
  sim::SimParams p;
  if (!sim::parse_illumination(o.scene, p.scene.illumination))
    return Error{"--scene '" + o.scene + "': expected day, night-lit or night-dark"};
  if (!parse_size(o.rgb_size, p.rgb_size))
    return Error{"--rgb-size '" + o.rgb_size + "': expected WxH, e.g. 1920x1200"};
  if (std::string e = common_settings(o, p.sensor, p.event_size, p.transform, p.model); !e.empty())
    return Error{e};
  p.scene.duration_s = o.seconds;
  p.scene.seed = o.seed;
  p.scene.moving_objects = o.objects;
  p.scene.standing_objects = o.standing;
  p.scene.parked_vehicles = o.parked;
  p.scene.shadows = o.shadows == "on";
  p.scene.wiggle = o.wiggle == "on";
  p.rgb_fps = o.rgb_fps;
  p.exposure_ms = o.exposure_ms;
  p.event_step = Microseconds{o.event_step_us};
  p.shake_px = o.shake;
  p.noise = o.noise == "on";
  p.background_rate_hz = o.noise_rate;
  p.gallery = o.gallery;
  return sim::simulate(p, o.out, progress);
}

int run(const SimulateOptions& o) {
  sim::Progress progress;
  if (!o.quiet) {
    progress = [](double f, const std::string& status) {
      std::cerr << "simulate: " << std::lround(f * 100) << "% " << status << std::endl;
    };
  }
  auto r = o.from_video.empty() ? run_scene(o, progress) : run_video(o, progress);
  if (!r) {
    std::cerr << "evfuse simulate: " << r.error().message << "\n";
    return 2;
  }
  if (o.json) {
    std::cout << summary_json(o, r.value()).dump() << std::endl;
  } else {
    const auto& s = r.value();
    std::cout << "wrote " << o.out << ": " << s.frames << " RGB frames, " << s.events.events
              << " events (" << s.events.events_per_s << " ev/s, ON/OFF " << s.events.on_off_ratio
              << ", 100 Hz flicker share " << s.events.flicker_fraction << ") in " << s.wall_s
              << " s\n";
  }
  return 0;
}

}  // namespace

void add_simulate(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "simulate",
      "Synthetic roadside event + RGB recording with ground truth (transform, OpenLABEL boxes), "
      "or events from a real video seen from a second viewpoint (--from-video)");
  auto o = std::make_shared<SimulateOptions>();
  const auto on_off = CLI::IsMember({"on", "off"});
  cmd->footer(
      "Output: DIR/rgb/NNNNNN.png, DIR/rgb_timestamps.csv (frame,t_us), DIR/events.raw (EVT 3.0, "
      "same microseconds), DIR/calibration_gt.yaml (transform: 9 numbers, event px -> RGB px), "
      "DIR/labels_rgb.json (L-RGB, RGB px) and DIR/labels_eb.json (L-EB, moving objects, event "
      "px), OpenLABEL 1.0.0; DIR/rgb_shake.csv with --shake; DIR/gallery/ with --gallery.");
  cmd->add_option("--out", o->out, "output folder (created; earlier frames are removed)")
      ->required();
  cmd->add_option("--seconds", o->seconds, "duration, s (default 4; video: whole video)")
      ->each([o](const std::string&) { o->seconds_set = true; });
  cmd->add_option("--seed", o->seed, "random seed; same seed = byte-identical output (default 1)");
  cmd->add_option("--scene", o->scene, "illumination: day | night-lit | night-dark (default day)");
  cmd->add_option("--rgb-size", o->rgb_size, "RGB image WxH (default 1920x1200)");
  cmd->add_option("--rgb-fps", o->rgb_fps, "RGB frame rate, Hz (default 50; video: its own)")
      ->each([o](const std::string&) { o->rgb_fps_set = true; });
  cmd->add_option("--exposure-ms", o->exposure_ms,
                  "RGB exposure, ms, centred on the frame time; 0 = per scene (day 4, night-lit "
                  "10, night-dark 16), at most 0.9 / fps (default 0)");
  cmd->add_option("--event-size", o->event_size, "event sensor WxH (default 640x480)");
  cmd->add_option("--event-step-us", o->event_step_us,
                  "sampling period of the event view's log intensity, us (default 1000)");
  cmd->add_option("--transform", o->transform,
                  "event -> RGB transform: 9 numbers, row-major, comma or space separated "
                  "(default: scale 2.5 at 640x480 -> 1920x1200, 0.7 deg, slight shift and "
                  "perspective)");
  cmd->add_option("--transform-model", o->transform_model,
                  "affine | homography: the family of --transform and of the default "
                  "(default homography)");
  cmd->add_option("--objects", o->objects, "moving traffic objects, 0..200 (default 12)");
  cmd->add_option("--standing", o->standing, "standing traffic objects, 0..20 (default 2)");
  cmd->add_option("--parked", o->parked, "parked vehicles, 0..14 (default 6)");
  cmd->add_option("--shake", o->shake, "RGB camera shake amplitude, px; 0 = off (default 0)");
  cmd->add_option("--shadows", o->shadows, "on | off: shadows moving with objects (day)")
      ->check(on_off);
  cmd->add_option("--wiggle", o->wiggle, "on | off: trees and flags move in the wind")
      ->check(on_off);
  cmd->add_option("--noise", o->noise,
                  "on | off: RGB sensor noise, event background noise and hot pixels")
      ->check(on_off);
  cmd->add_option("--noise-rate", o->noise_rate,
                  "event background noise per pixel, Hz; < 0 = per scene (day 0.05, night-lit "
                  "0.2, night-dark 0.5; video 0.05) (default -1)");
  cmd->add_option("--contrast", o->contrast, "mean ON/OFF contrast threshold, log units (0.2)");
  cmd->add_option("--contrast-sigma", o->contrast_sigma,
                  "per-pixel standard deviation of the thresholds (0.03)");
  cmd->add_option("--refractory-us", o->refractory_us, "refractory period, us (200)");
  cmd->add_option("--hot-pixels", o->hot_pixels, "fraction of hot pixels, 0..0.01 (5e-5)");
  cmd->add_flag("--gallery", o->gallery,
                "write DIR/gallery/<scene>_{rgb,events,overlay}.png of the middle frame (events "
                "of the 5 ms centred on it, overlay warped with the ground-truth transform)");
  cmd->add_option("--from-video", o->from_video,
                  "convert this video instead of simulating: RGB = its frames, events from the "
                  "frames warped into the event view (inverse of --transform); no object labels");
  cmd->add_flag("--json", o->json,
                "print a JSON summary: files, frames, events, events_per_s, on_off_ratio, "
                "flicker_fraction_100hz, objects, labels, transform, wall_s");
  cmd->add_flag("--quiet", o->quiet, "no progress lines on stderr");
  cmd->callback([o, &exit_code] { exit_code = run(*o); });
}

}  // namespace evfuse::cli
