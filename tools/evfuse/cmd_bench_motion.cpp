#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>

#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "commands.hpp"
#include "evfuse/config/document.hpp"
#include "evfuse/core/stats.hpp"
#include "evfuse/vision/config.hpp"
#include "evfuse/vision/motion.hpp"

namespace evfuse::cli {

namespace {

using json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;
namespace vis = vision;

struct MotionBenchOptions {
  std::string video = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
  std::string config;
  int width = 1920;
  int height = 1200;
  int frames = 20;
  int repeat = 3;
  int threads = 1;
  bool json = false;
};

/// @brief The benchmark's input: video frames resized to the camera's size, BGR and grey.
struct Frames {
  std::vector<cv::Mat> bgr;
  std::vector<cv::Mat> gray;
};

Result<Frames> load_frames(const MotionBenchOptions& o) {
  cv::VideoCapture cap(o.video);
  if (!cap.isOpened()) return Error{o.video + ": cannot open the video"};
  Frames f;
  cv::Mat img;
  while (static_cast<int>(f.bgr.size()) < o.frames && cap.read(img)) {
    cv::Mat big;
    cv::resize(img, big, cv::Size(o.width, o.height), 0, 0, cv::INTER_LINEAR);
    cv::Mat g;
    cv::cvtColor(big, g, cv::COLOR_BGR2GRAY);
    f.bgr.push_back(std::move(big));
    f.gray.push_back(std::move(g));
  }
  if (static_cast<int>(f.bgr.size()) < o.frames) {
    return Error{o.video + ": has " + std::to_string(f.bgr.size()) + " frames, --frames asks for " +
                 std::to_string(o.frames)};
  }
  return f;
}

/// @brief Frame indices 0, 1, ..., n-1, n-2, ..., 1, 0, 1, ...: consecutive frames are always
/// neighbours in the video, so every step sees real frame-to-frame change and no jump.
std::size_t ping_pong(std::size_t step, std::size_t n) {
  if (n < 2) return 0;
  const std::size_t period = 2 * (n - 1);
  const std::size_t k = step % period;
  return k < n ? k : period - k;
}

struct Timing {
  double median_ms = 0;
  double p90_ms = 0;
  double mean_ms = 0;
};

/// @brief Runs `step(frame index)` over the ping-pong sequence: 4 untimed warm-up steps (history,
/// buffers), then `timed` steps, each timed on its own.
Timing measure(std::size_t n, std::size_t timed, const std::function<void(std::size_t)>& step) {
  std::size_t s = 0;
  for (; s < 4; ++s) step(ping_pong(s, n));
  std::vector<double> ms;
  ms.reserve(timed);
  double sum = 0;
  for (std::size_t k = 0; k < timed; ++k, ++s) {
    const auto t0 = Clock::now();
    step(ping_pong(s, n));
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    sum += ms.back();
  }
  Timing t;
  t.mean_ms = sum / static_cast<double>(timed);
  t.median_ms = quantile(ms, 0.5);
  t.p90_ms = quantile(ms, 0.9);
  return t;
}

/// @brief One measured stage: its name, what it runs, and the step function.
struct Stage {
  std::string name;
  std::string description;
  std::function<void(std::size_t)> step;
};

/// @brief (name, scale) pairs: scale 1, the extra scales asked for, and the YAML's own scale
/// (named `<prefix>_default`) when it is none of those.
std::vector<std::pair<std::string, double>> scales(const std::string& prefix,
                                                   std::vector<double> fixed, double yaml) {
  std::vector<std::pair<std::string, double>> out;
  char buf[32];
  for (const double s : fixed) {
    std::snprintf(buf, sizeof buf, "%g", s);
    out.emplace_back(prefix + "_scale_" + buf, s);
  }
  if (std::find(fixed.begin(), fixed.end(), yaml) == fixed.end()) {
    out.emplace_back(prefix + "_default", yaml);
  }
  return out;
}

std::string scale_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}

std::vector<Stage> stages(const Frames& f, const vis::MotionPipeline::Params& yaml) {
  std::vector<Stage> out;
  auto mask = std::make_shared<cv::Mat>();
  out.push_back({"baseline", "cv::absdiff + cv::threshold of two grey frames",
                 [&f, mask, t = yaml.mask.threshold](std::size_t i) {
                   cv::absdiff(f.gray[i], f.gray[i == 0 ? 1 : i - 1], *mask);
                   cv::threshold(*mask, *mask, t, 255, cv::THRESH_BINARY);
                 }});
  out.push_back({"bgr_to_gray", "cv::cvtColor BGR -> grey (part of every stage fed BGR)",
                 [&f, mask](std::size_t i) { cv::cvtColor(f.bgr[i], *mask, cv::COLOR_BGR2GRAY); }});
  auto two = std::make_shared<vis::TwoFrameMotion>(yaml.mask);
  out.push_back({"two_frame", "TwoFrameMotion on BGR frames, the YAML's motion.mask",
                 [&f, two, mask](std::size_t i) { two->process(f.bgr[i], *mask); }});
  auto three = std::make_shared<vis::ThreeFrameMotion>(yaml.mask);
  out.push_back({"three_frame", "ThreeFrameMotion on BGR frames, the YAML's motion.mask",
                 [&f, three, mask](std::size_t i) { three->process(f.bgr[i], *mask); }});
  for (const auto& [name, scale] : scales("knn", {1.0}, yaml.knn_params.scale)) {
    auto p = yaml.knn_params;
    p.scale = scale;
    auto knn = std::make_shared<vis::KnnRefinement>(p);
    out.push_back({name, "KnnRefinement::update on grey frames, scale " + scale_text(scale),
                   [&f, knn, mask](std::size_t i) { knn->update(f.gray[i], *mask); }});
  }
  for (const auto& [name, scale] : scales("flow", {1.0, 0.5}, yaml.camera.scale)) {
    auto p = yaml.camera;
    p.scale = scale;
    auto rej = std::make_shared<vis::CameraMotionRejector>(p);
    auto aligned = std::make_shared<cv::Mat>();
    out.push_back({name,
                   "CameraMotionRejector::process (Shi-Tomasi + LK + warp) on grey frames, scale " +
                       scale_text(scale),
                   [&f, rej, aligned](std::size_t i) {
                     vis::GlobalMotion m;
                     rej->process(f.gray[i], m, *aligned);
                   }});
  }
  auto pipe = std::make_shared<vis::MotionPipeline>(yaml);
  out.push_back({"pipeline_default", "MotionPipeline with the YAML's motion section, BGR frames",
                 [&f, pipe](std::size_t i) { pipe->process(f.bgr[i]); }});
  return out;
}

std::filesystem::path default_motion_config() {
  if (std::filesystem::exists(EVFUSE_INSTALLED_CONFIG_DIR "/motion.yaml")) {
    return EVFUSE_INSTALLED_CONFIG_DIR "/motion.yaml";
  }
  return EVFUSE_SOURCE_CONFIG_DIR "/motion.yaml";
}

/// @brief The `motion:` section of `file`, validated; errors as "file:line: key 'k': ...".
Result<vis::MotionPipeline::Params> load_motion(const std::filesystem::path& file) {
  auto doc = config::Document::open(file);
  if (!doc) return doc.error();
  try {
    auto p = vis::motion_from_yaml(doc->root().section("motion"));
    const auto issues = p.validate();
    if (!issues.empty()) return Error{doc->format(issues.front())};
    return p;
  } catch (const config::ConfigError& e) {
    return Error{e.what()};
  }
}

json describe(const vis::MotionPipeline::Params& p) {
  return {{"difference", std::string(vis::to_string(p.difference))},
          {"threshold", p.mask.threshold},
          {"blur_kernel", p.mask.blur_kernel},
          {"open_kernel", p.mask.open_kernel},
          {"close_kernel", p.mask.close_kernel},
          {"stabilise", p.stabilise},
          {"camera_motion_scale", p.camera.scale},
          {"knn", p.knn},
          {"knn_scale", p.knn_params.scale},
          {"gate_by_tracks", p.gate_by_tracks}};
}

json run_bench(const MotionBenchOptions& o, const std::filesystem::path& config, const Frames& f,
               const vis::MotionPipeline::Params& yaml) {
  cv::setNumThreads(o.threads);
  const std::size_t timed = static_cast<std::size_t>(o.frames) * static_cast<std::size_t>(o.repeat);
  json report = {{"video", o.video},
                 {"config", config.string()},
                 {"width", o.width},
                 {"height", o.height},
                 {"frames", o.frames},
                 {"repeat", o.repeat},
                 {"timed_frames_per_stage", timed},
                 {"opencv_threads", o.threads},
                 {"yaml", describe(yaml)},
                 {"goal_two_frame_ms", 5.0},
                 {"paper_motion_ms", 10.0},
                 {"stages", json::object()}};
  double baseline = 0;
  for (const Stage& s : stages(f, yaml)) {
    std::cerr << "bench motion: " << s.name << std::endl;
    const Timing t = measure(f.bgr.size(), timed, s.step);
    if (s.name == "baseline") baseline = t.median_ms;
    report["stages"][s.name] = {{"median_ms", t.median_ms},
                                {"p90_ms", t.p90_ms},
                                {"mean_ms", t.mean_ms},
                                {"ratio_to_baseline", baseline > 0 ? t.median_ms / baseline : 0.0},
                                {"runs", s.description}};
  }
  const double two = report["stages"]["two_frame"]["median_ms"].get<double>();
  report["two_frame_goal_met"] = two <= 5.0;
  report["pipeline_realtime_50hz"] =
      report["stages"]["pipeline_default"]["median_ms"].get<double>() <= 20.0;
  return report;
}

void print_text(const json& r) {
  std::printf("evfuse bench motion: %dx%d, %d frames of %s x %d passes, %d OpenCV thread(s)\n",
              r["width"].get<int>(), r["height"].get<int>(), r["frames"].get<int>(),
              r["video"].get<std::string>().c_str(), r["repeat"].get<int>(),
              r["opencv_threads"].get<int>());
  std::printf("config: %s\n\n", r["config"].get<std::string>().c_str());
  std::printf("%-18s %10s %10s %12s  %s\n", "stage", "median ms", "p90 ms", "x baseline", "runs");
  for (const auto& [name, s] : r["stages"].items()) {
    std::printf("%-18s %10.3f %10.3f %12.2f  %s\n", name.c_str(), s["median_ms"].get<double>(),
                s["p90_ms"].get<double>(), s["ratio_to_baseline"].get<double>(),
                s["runs"].get<std::string>().c_str());
  }
  std::printf("\ngoal two-frame <= 5 ms: %s; default pipeline within 20 ms (50 fps): %s\n",
              r["two_frame_goal_met"].get<bool>() ? "met" : "NOT met",
              r["pipeline_realtime_50hz"].get<bool>() ? "yes" : "no");
}

}  // namespace

void add_bench_motion(CLI::App& bench, int& exit_code) {
  auto* cmd = bench.add_subcommand(
      "motion",
      "ms per RGB frame (default 1920x1200) of the motion stages: two-/three-frame difference, "
      "KNN, camera-motion flow check, the configured pipeline, and an absdiff baseline");
  auto o = std::make_shared<MotionBenchOptions>();
  cmd->add_option("--video", o->video, "input video (frames are resized to --width x --height)")
      ->capture_default_str();
  cmd->add_option("--config", o->config,
                  "YAML with a motion: section (default: the installed or source "
                  "deploy/config/motion.yaml)");
  cmd->add_option("--width", o->width, "frame width, px")
      ->capture_default_str()
      ->check(CLI::Range(16, 8192));
  cmd->add_option("--height", o->height, "frame height, px")
      ->capture_default_str()
      ->check(CLI::Range(16, 8192));
  cmd->add_option("--frames", o->frames, "video frames loaded (played back and forth)")
      ->capture_default_str()
      ->check(CLI::Range(3, 1000));
  cmd->add_option("--repeat", o->repeat, "timed steps per stage = frames x repeat")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--threads", o->threads, "OpenCV threads (cv::setNumThreads; 1 = one core)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  cmd->add_flag("--json", o->json, "print the report as JSON");
  cmd->callback([o, &exit_code] {
    const std::filesystem::path config =
        o->config.empty() ? default_motion_config() : std::filesystem::path(o->config);
    auto yaml = load_motion(config);
    if (!yaml) {
      std::cerr << "evfuse bench motion: " << yaml.error().message << "\n";
      exit_code = 2;
      return;
    }
    auto frames = load_frames(*o);
    if (!frames) {
      std::cerr << "evfuse bench motion: " << frames.error().message << "\n";
      exit_code = 1;
      return;
    }
    const json report = run_bench(*o, config, frames.value(), yaml.value());
    if (o->json) {
      std::cout << report.dump(2) << std::endl;
    } else {
      print_text(report);
    }
  });
}

}  // namespace evfuse::cli
