// evfuse bench detect: ms per frame of the detector's stages (letterbox, inference, decode +
// NMS) for each model, with 1 and 2 OpenCV threads, on one real frame resized to 960x600.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "commands.hpp"
#include "evfuse/core/stats.hpp"
#include "evfuse/detect/backend.hpp"

namespace evfuse::cli {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

struct BenchDetectOptions {
  std::vector<std::string> models;  // NAME=PATH
  std::string image = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
  int width = 960, height = 600;
  int repeat = 30, warmup = 3;
  std::vector<int> threads{1, 2};
  float conf = 0.3f, iou = 0.45f;
  bool json = false;
};

struct NamedModel {
  std::string name;
  fs::path path;
};

/// @brief --model NAME=PATH (or PATH, named after its stem), else the defaults: the trained
/// deploy/models/{rgb,eb}.onnx when they exist and the generated YOLOv7-tiny-shaped graph.
/// Defaults that are missing are listed in `skipped` with the reason.
std::vector<NamedModel> models_of(const BenchDetectOptions& o, json& skipped) {
  std::vector<NamedModel> out;
  for (const auto& m : o.models) {
    const auto eq = m.find('=');
    if (eq != std::string::npos && eq > 0) {
      out.push_back({m.substr(0, eq), m.substr(eq + 1)});
    } else {
      out.push_back({fs::path(m).stem().string(), m});
    }
  }
  if (!out.empty()) return out;
  for (const char* name : {"rgb", "eb"}) {
    const fs::path p = fs::path(EVFUSE_SOURCE_MODELS_DIR) / (std::string(name) + ".onnx");
    if (fs::exists(p)) {
      out.push_back({name, p});
    } else {
      skipped[name] = p.string() + " does not exist (not trained yet)";
    }
  }
  const std::string graph = EVFUSE_BENCH_GRAPH;
  if (!graph.empty() && fs::exists(graph)) {
    out.push_back({"yolov7_tiny_shaped", graph});
  } else {
    skipped["yolov7_tiny_shaped"] =
        graph.empty() ? std::string(EVFUSE_BENCH_GRAPH_SKIPPED) : graph + " was not generated";
  }
  return out;
}

/// @brief The frame: an image file, or the first frame of a video, resized to width x height.
Result<cv::Mat> load_frame(const BenchDetectOptions& o) {
  cv::Mat img = cv::imread(o.image, cv::IMREAD_COLOR);
  if (img.empty()) {
    cv::VideoCapture cap(o.image);
    if (!cap.isOpened() || !cap.read(img) || img.empty()) {
      return Error{o.image + ": cannot read an image or a video frame"};
    }
  }
  if (img.size() != cv::Size(o.width, o.height)) {
    cv::Mat resized;
    cv::resize(img, resized, cv::Size(o.width, o.height), 0, 0, cv::INTER_LINEAR);
    img = resized;
  }
  return img;
}

json timing(std::vector<double> ms) {
  return {{"median_ms", quantile(ms, 0.5)}, {"p90_ms", quantile(ms, 0.9)}};
}

/// @brief One model at one thread count: `warmup` untimed runs, then `repeat` timed ones.
Result<json> bench_one(const BenchDetectOptions& o, const NamedModel& m, int threads,
                       const cv::Mat& frame) {
  detect::OnnxParams p;
  p.model = m.path;
  p.conf_threshold = o.conf;
  p.iou_threshold = o.iou;
  p.threads = threads;
  auto backend = detect::make_onnx_backend(p);
  if (!backend) return backend.error();
  detect::Backend& b = *backend.value();
  cv::setNumThreads(threads);
  for (int i = 0; i < o.warmup; ++i) b.detect(frame);
  std::vector<double> pre, inf, post, total;
  std::size_t detections = 0;
  for (int i = 0; i < o.repeat; ++i) {
    const auto t0 = Clock::now();
    detections = b.detect(frame).size();
    total.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    pre.push_back(b.times().preprocess.count());
    inf.push_back(b.times().inference.count());
    post.push_back(b.times().postprocess.count());
  }
  return json{{"letterbox", timing(pre)}, {"inference", timing(inf)}, {"decode_nms", timing(post)},
              {"total", timing(total)},   {"detections", detections}, {"describe", b.describe()}};
}

json run_bench(const BenchDetectOptions& o, const cv::Mat& frame, int& exit_code) {
  json report = {{"image", o.image},
                 {"frame", std::to_string(frame.cols) + "x" + std::to_string(frame.rows)},
                 {"repeat", o.repeat},
                 {"warmup", o.warmup},
                 {"conf", o.conf},
                 {"iou", o.iou},
                 {"models", json::object()},
                 {"skipped", json::object()}};
  for (const NamedModel& m : models_of(o, report["skipped"])) {
    json entry = {{"path", m.path.string()}, {"threads", json::object()}};
    for (const int t : o.threads) {
      std::cerr << "bench detect: " << m.name << ", " << t << " thread(s)" << std::endl;
      auto r = bench_one(o, m, t, frame);
      if (!r) {
        std::cerr << "evfuse bench detect: " << m.name << ": " << r.error().message << "\n";
        entry["error"] = r.error().message;
        exit_code = 2;
        break;
      }
      entry["describe"] = r.value()["describe"];
      r.value().erase("describe");
      entry["threads"][std::to_string(t)] = std::move(r.value());
    }
    report["models"][m.name] = std::move(entry);
  }
  return report;
}

void print_text(const json& r) {
  std::printf("evfuse bench detect: %s frame of %s, median / p90 ms over %d runs\n",
              r["frame"].get<std::string>().c_str(), r["image"].get<std::string>().c_str(),
              r["repeat"].get<int>());
  std::printf("%-20s %7s %17s %17s %17s %17s\n", "model", "threads", "letterbox", "inference",
              "decode+NMS", "total");
  for (const auto& [name, m] : r["models"].items()) {
    for (const auto& [t, s] : m["threads"].items()) {
      std::printf("%-20s %7s", name.c_str(), t.c_str());
      for (const char* k : {"letterbox", "inference", "decode_nms", "total"}) {
        std::printf(" %8.2f / %6.2f", s[k]["median_ms"].get<double>(),
                    s[k]["p90_ms"].get<double>());
      }
      std::printf("\n");
    }
    if (m.contains("error"))
      std::printf("%-20s error: %s\n", name.c_str(), m["error"].get<std::string>().c_str());
  }
  for (const auto& [name, why] : r["skipped"].items()) {
    std::printf("%-20s skipped: %s\n", name.c_str(), why.get<std::string>().c_str());
  }
}

}  // namespace

void add_bench_detect(CLI::App& bench, int& exit_code) {
  auto* cmd = bench.add_subcommand(
      "detect",
      "ms per frame of letterbox, inference and decode+NMS (median, p90) for each model with 1 "
      "and 2 threads, on a real frame resized to 960x600");
  auto o = std::make_shared<BenchDetectOptions>();
  cmd->add_option("--model", o->models,
                  "NAME=PATH of an ONNX model (repeatable; default: deploy/models/rgb.onnx and "
                  "eb.onnx when they exist, and the generated YOLOv7-tiny-shaped graph)");
  cmd->add_option("--image", o->image, "image or video (its first frame)")->capture_default_str();
  cmd->add_option("--width", o->width, "frame width, px")
      ->capture_default_str()
      ->check(CLI::Range(16, 8192));
  cmd->add_option("--height", o->height, "frame height, px")
      ->capture_default_str()
      ->check(CLI::Range(16, 8192));
  cmd->add_option("--repeat", o->repeat, "timed runs per model and thread count")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--warmup", o->warmup, "untimed runs first")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--threads", o->threads, "OpenCV thread counts to measure")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  cmd->add_option("--conf", o->conf, "score threshold")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--iou", o->iou, "NMS IoU threshold")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--json", o->json, "print the report as JSON");
  cmd->callback([o, &exit_code] {
    auto frame = load_frame(*o);
    if (!frame) {
      std::cerr << "evfuse bench detect: " << frame.error().message << "\n";
      exit_code = 2;
      return;
    }
    const json report = run_bench(*o, frame.value(), exit_code);
    if (o->json) {
      std::cout << report.dump(2) << std::endl;
    } else {
      print_text(report);
    }
  });
}

}  // namespace evfuse::cli
