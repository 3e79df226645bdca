// evfuse detect: the detector service's core (DetectorCore over detect::make_backend) on image
// files or a video, written as OpenLABEL 1.0.0 (and annotated PNGs). Everything is checked and
// the model loaded before any output exists; a failure leaves nothing behind.
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "commands.hpp"
#include "detector/detector_core.hpp"
#include "detector/params.hpp"
#include "evfuse/config/document.hpp"
#include "evfuse/core/atomic_file.hpp"
#include "evfuse/io/openlabel.hpp"
#include "evfuse/vision/frame_source.hpp"

namespace evfuse::cli {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

struct DetectOptions {
  std::string model, image, images, video, config, class_map, backend, out, draw, timestamps;
  float conf = 0, iou = 0;
  int threads = 1;
  int progress_every = 100;
  bool json = false, quiet = false;
  // Which of the overriding options were given (CLI11 counts).
  bool has_conf = false, has_iou = false, has_threads = false;
};

/// @brief Where the frames come from: image files (sorted) or a video.
struct Input {
  std::vector<fs::path> files;
  std::vector<Microseconds> times;  ///< Per file, from --timestamps (empty: 0).
  std::string video;
  std::string description;
};

/// @brief Everything checked before a frame is read.
struct Setup {
  detect::DetectorParams detector;
  std::unique_ptr<detect::Backend> backend;
  Input input;
  fs::path config;
};

fs::path default_detector_config() {
  const fs::path installed = fs::path(EVFUSE_INSTALLED_CONFIG_DIR) / "detector_rgb.yaml";
  if (fs::exists(installed)) return installed;
  return fs::path(EVFUSE_SOURCE_CONFIG_DIR) / "detector_rgb.yaml";
}

/// @brief The option that set a key of the `detector:` section, "" when the YAML did.
std::string option_of(const std::string& key, const DetectOptions& o) {
  if (key.ends_with(".model") && !o.model.empty()) return "--model";
  if (key.ends_with(".conf_threshold") && o.has_conf) return "--conf";
  if (key.ends_with(".iou_threshold") && o.has_iou) return "--iou";
  if (key.ends_with(".threads") && o.has_threads) return "--threads";
  if (key.ends_with(".class_map") && !o.class_map.empty()) return "--class-map";
  return "";
}

/// @brief The command line over the YAML's detector section (--model alone means the ONNX
/// backend, also over a config that chose the cluster one).
Status apply_options(const DetectOptions& o, detect::DetectorParams& d) {
  if (!o.backend.empty()) {
    d.backend = o.backend == "cluster" ? detect::DetectorParams::Kind::kCluster
                                       : detect::DetectorParams::Kind::kOnnx;
  } else if (!o.model.empty()) {
    d.backend = detect::DetectorParams::Kind::kOnnx;
  }
  if (!o.model.empty()) d.onnx.model = o.model;
  if (o.has_conf) d.onnx.conf_threshold = o.conf;
  if (o.has_iou) d.onnx.iou_threshold = o.iou;
  if (o.has_threads) d.onnx.threads = o.threads;
  if (!o.class_map.empty()) {
    d.onnx.class_map = o.class_map;
    if (d.backend == detect::DetectorParams::Kind::kCluster) {
      auto m = detect::ClassMap::load(o.class_map);
      if (!m) return Error{"--class-map: " + m.error().message};
      d.cluster.classes = std::move(m.value());
    }
  }
  return {};
}

/// @brief The detector section of `file` (a service YAML such as detector_rgb.yaml, or a file
/// with only `detector:`), strict about unknown keys, with the options applied and validated.
/// Errors name the file, line and key, or the option that set the value.
Result<detect::DetectorParams> load_detector(const fs::path& file, const DetectOptions& o) {
  auto doc = config::Document::open(file);
  if (!doc) return doc.error();
  try {
    const config::Node root = doc->root();
    config::Issues issues;
    detect::DetectorParams d;
    if (root.has("service")) {  // the whole service file: every section is checked
      detector::Params p = detector::Params::from_yaml(root);
      doc->check_unknown_keys();
      if (Status s = apply_options(o, p.detector); !s) return s.error();
      d = p.detector;
      issues = p.validate();
    } else {
      d = detect::detector_from_yaml(root.section("detector"));
      doc->check_unknown_keys();
      if (Status s = apply_options(o, d); !s) return s.error();
      issues = d.validate();
    }
    if (issues.empty()) return d;
    const std::string option = option_of(issues.front().key, o);
    if (!option.empty()) return Error{option + ": " + issues.front().message};
    return Error{doc->format(issues.front())};
  } catch (const config::ConfigError& e) {
    return Error{e.what()};
  }
}

/// @brief Each image's time from --timestamps (rows `name,t_us`, e.g. rgb_timestamps.csv).
Status add_times(const DetectOptions& o, Input& in) {
  if (o.timestamps.empty()) return {};
  if (!in.video.empty()) return Error{"--timestamps: only with --image or --images"};
  auto rows = vision::read_frame_stamps(o.timestamps);
  if (!rows) return Error{"--timestamps: " + rows.error().message};
  std::map<std::string, Microseconds> by_name;
  for (const auto& r : *rows) by_name[r.frame] = r.t;
  for (const auto& f : in.files) {
    const auto it = by_name.find(f.filename().string());
    if (it == by_name.end())
      return Error{"--timestamps " + o.timestamps + ": no row for " + f.filename().string()};
    in.times.push_back(it->second);
  }
  return {};
}

Result<Input> list_input(const DetectOptions& o) {
  const int given = !o.image.empty() + !o.images.empty() + !o.video.empty();
  if (given != 1) return Error{"give exactly one of --image, --images, --video"};
  Input in;
  std::error_code ec;
  if (!o.image.empty()) {
    if (!fs::is_regular_file(o.image, ec)) return Error{"--image " + o.image + ": no such file"};
    in.files = {o.image};
    in.description = o.image;
  } else if (!o.images.empty()) {
    if (!fs::is_directory(o.images, ec)) return Error{"--images " + o.images + ": no such folder"};
    for (const auto& e : fs::directory_iterator(o.images, ec)) {
      if (e.is_regular_file() && vision::is_image_file(e.path())) in.files.push_back(e.path());
    }
    if (ec) return Error{"--images " + o.images + ": " + ec.message()};
    std::sort(in.files.begin(), in.files.end(),
              [](const fs::path& a, const fs::path& b) { return a.filename() < b.filename(); });
    if (in.files.empty()) {
      return Error{"--images " + o.images + ": no image files (.png, .jpg, .bmp, .tif, ...)"};
    }
    in.description = o.images;
  } else {
    if (!fs::is_regular_file(o.video, ec)) return Error{"--video " + o.video + ": no such file"};
    cv::VideoCapture cap(o.video);
    if (!cap.isOpened()) return Error{"--video " + o.video + ": cannot open the video"};
    in.video = o.video;
    in.description = o.video;
  }
  if (Status s = add_times(o, in); !s) return s.error();
  return in;
}

/// @brief --out must be a writable file path, --draw a folder path whose parent exists.
Status check_outputs(const DetectOptions& o) {
  config::Issues issues;
  config::require_writable_file(issues, "--out", o.out);
  if (!issues.empty()) return Error{"--out: " + issues.front().message};
  if (o.draw.empty()) return {};
  std::error_code ec;
  const fs::path draw = fs::absolute(o.draw, ec);
  if (fs::exists(draw, ec) && !fs::is_directory(draw, ec)) {
    return Error{"--draw " + o.draw + ": exists and is not a folder"};
  }
  if (!fs::is_directory(draw.parent_path(), ec) || access(draw.parent_path().c_str(), W_OK) != 0) {
    return Error{"--draw " + o.draw + ": expected a folder in an existing, writable folder"};
  }
  return {};
}

Result<Setup> prepare(const DetectOptions& o) {
  Setup s;
  auto input = list_input(o);
  if (!input) return input.error();
  s.input = std::move(input.value());
  if (o.model.empty() && o.config.empty() && o.backend != "cluster") {
    return Error{
        "--model is required (or --config with a detector: section, or --backend "
        "cluster)"};
  }
  s.config = o.config.empty() ? default_detector_config() : fs::path(o.config);
  auto d = load_detector(s.config, o);
  if (!d) return d.error();
  s.detector = std::move(d.value());
  if (Status st = check_outputs(o); !st) return st.error();
  auto backend = detect::make_backend(s.detector);
  if (!backend) return backend.error();
  s.backend = std::move(backend.value());
  return s;
}

/// @brief Reads frames one by one: image files in order, or the video's frames.
class FrameReader {
 public:
  explicit FrameReader(const Input& in) : in_(in) {
    if (!in.video.empty()) cap_.open(in.video);
  }

  /// @brief The next frame (BGR CV_8UC3 or grey CV_8UC1) into `out`; false at the end; an
  /// unreadable file is an error.
  Result<bool> next(cv::Mat& out, std::string& name, Microseconds& t) {
    if (!in_.video.empty()) {
      if (!cap_.read(out)) return false;
      t = Microseconds{static_cast<std::int64_t>(cap_.get(cv::CAP_PROP_POS_MSEC) * 1000.0)};
      name = "";
      ++index_;
      return true;
    }
    if (index_ >= in_.files.size()) return false;
    t = in_.times.empty() ? Microseconds{0} : in_.times[index_];
    const fs::path& f = in_.files[index_++];
    cv::Mat raw = cv::imread(f.string(), cv::IMREAD_UNCHANGED);
    if (raw.empty()) return Error{f.string() + ": cannot read the image"};
    if (raw.depth() != CV_8U) return Error{f.string() + ": expected 8-bit pixels"};
    if (raw.channels() == 4) {
      cv::cvtColor(raw, out, cv::COLOR_BGRA2BGR);
    } else if (raw.channels() == 1 || raw.channels() == 3) {
      out = raw;
    } else {
      return Error{f.string() + ": expected 1, 3 or 4 channels"};
    }
    name = f.filename().string();
    return true;
  }

 private:
  const Input& in_;
  cv::VideoCapture cap_;
  std::size_t index_ = 0;
};

cv::Scalar colour(std::uint32_t class_id) {
  static const cv::Scalar palette[] = {{0, 200, 255}, {255, 128, 0}, {0, 255, 0},  {255, 0, 255},
                                       {0, 0, 255},   {255, 255, 0}, {128, 0, 255}};
  return palette[class_id % std::size(palette)];
}

/// @brief The frame with each box, its class and score.
cv::Mat annotate(const cv::Mat& image, const std::vector<Detection>& dets,
                 const detect::ClassMap& classes) {
  cv::Mat out;
  if (image.channels() == 1) {
    cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  } else {
    out = image.clone();
  }
  for (auto it = dets.rbegin(); it != dets.rend(); ++it) {  // the best box drawn last, on top
    const Detection& d = *it;
    const cv::Scalar c = colour(d.class_id);
    const cv::Rect r(cv::Point(cvRound(d.box.x), cvRound(d.box.y)),
                     cv::Size(cvRound(d.box.width), cvRound(d.box.height)));
    cv::rectangle(out, r, c, 2);
    char label[64];
    std::snprintf(label, sizeof label, "%s %.2f",
                  classes.name(static_cast<int>(d.class_id)).c_str(), d.score);
    int base = 0;
    const cv::Size ts = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &base);
    const cv::Point org(r.x, std::max(ts.height + 2, r.y - 3));
    cv::rectangle(out, org + cv::Point(0, base), org + cv::Point(ts.width, -ts.height - 2), c,
                  cv::FILLED);
    cv::putText(out, label, org, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  return out;
}

/// @brief Annotated PNGs are written into a hidden folder beside --draw and moved into it at the
/// end, so a failed run leaves no PNG behind.
class DrawFolder {
 public:
  explicit DrawFolder(const std::string& target) {
    if (target.empty()) return;
    target_ = fs::absolute(target);
    staging_ = target_.parent_path() /
               ("." + target_.filename().string() + ".evfuse-detect-" + std::to_string(getpid()));
  }
  ~DrawFolder() {
    std::error_code ec;
    if (!staging_.empty()) fs::remove_all(staging_, ec);
  }
  DrawFolder(const DrawFolder&) = delete;
  DrawFolder& operator=(const DrawFolder&) = delete;

  bool enabled() const { return !target_.empty(); }

  Status write(const std::string& name, const cv::Mat& image) {
    std::error_code ec;
    if (!fs::exists(staging_, ec) && !fs::create_directory(staging_, ec)) {
      return Error{"--draw: cannot create " + staging_.string() + ": " + ec.message()};
    }
    const fs::path p = staging_ / name;
    if (!cv::imwrite(p.string(), image)) return Error{"--draw: cannot write " + p.string()};
    return {};
  }

  /// @brief Moves the PNGs into the target folder (made if missing).
  Status commit() {
    std::error_code ec;
    if (!enabled()) return {};
    if (!fs::exists(staging_, ec)) fs::create_directory(staging_, ec);
    if (!fs::exists(target_, ec)) {
      fs::rename(staging_, target_, ec);
      if (ec) return Error{"--draw " + target_.string() + ": " + ec.message()};
      staging_.clear();
      return {};
    }
    for (const auto& e : fs::directory_iterator(staging_, ec)) {
      fs::rename(e.path(), target_ / e.path().filename(), ec);
      if (ec) return Error{"--draw " + target_.string() + ": " + ec.message()};
    }
    return {};
  }

 private:
  fs::path target_, staging_;
};

std::string draw_name(std::size_t index, const std::string& image_name) {
  if (!image_name.empty()) return fs::path(image_name).stem().string() + ".png";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06zu.png", index);
  return buf;
}

io::LabelObject label_of(const Detection& d, const detect::ClassMap& classes, std::uint64_t uid) {
  io::LabelObject o;
  o.uid = "d" + std::to_string(uid);
  o.type = classes.name(static_cast<int>(d.class_id));
  o.name = o.type + "_" + std::to_string(uid);
  // Top-left corner and size (float, image px) -> OpenLABEL full_bbox centre and size.
  o.box = {static_cast<double>(d.box.x) + static_cast<double>(d.box.width) / 2,
           static_cast<double>(d.box.y) + static_cast<double>(d.box.height) / 2, d.box.width,
           d.box.height};
  o.score = d.score;
  return o;
}

json stage_json(const detector::StageStats& s) {
  return {{"mean_ms", s.mean_ms}, {"p50_ms", s.p50_ms}, {"p99_ms", s.p99_ms}};
}

/// @brief Runs every frame; writes the outputs only when all of them succeeded.
int run_detect(const DetectOptions& o) {
  auto setup = prepare(o);
  if (!setup) {
    std::cerr << "evfuse detect: " << setup.error().message << "\n";
    return 2;
  }
  const std::string model = setup->backend->describe();
  detector::DetectorCore core(std::move(setup->backend), kSourceRgb, 65536);
  const detect::ClassMap& classes = core.backend().classes();
  FrameReader reader(setup->input);
  DrawFolder draw(o.draw);
  io::LabelFile labels;
  labels.annotator = "evfuse detect";
  labels.comment = "detections of " + model + " on " + setup->input.description;
  labels.coordinate_frame = "rgb_pixels";
  std::map<std::string, std::uint64_t> per_class;
  std::uint64_t uid = 0;
  cv::Mat image;
  std::string name;
  Microseconds t{0};
  for (std::size_t index = 0;; ++index) {
    auto more = reader.next(image, name, t);
    if (!more) {
      std::cerr << "evfuse detect: " << more.error().message << "\n";
      return 2;
    }
    if (!more.value()) break;
    if (index == 0) {
      labels.image_width = image.cols;
      labels.image_height = image.rows;
    }
    auto result = core.detect(image, {Timestamp{t}, index, 0});
    if (!result) {
      std::cerr << "evfuse detect: " << (name.empty() ? "frame " + std::to_string(index) : name)
                << ": " << result.error().message << "\n";
      return 2;
    }
    io::LabelFrame frame{static_cast<std::int64_t>(index), t, name, {}, {}, true};
    for (const Detection& d : result->detections) {
      frame.objects.push_back(label_of(d, classes, uid++));
      ++per_class[frame.objects.back().type];
    }
    labels.frames.push_back(std::move(frame));
    if (draw.enabled()) {
      if (Status s =
              draw.write(draw_name(index, name), annotate(image, result->detections, classes));
          !s) {
        std::cerr << "evfuse detect: " << s.error().message << "\n";
        return 1;
      }
    }
    if (!o.quiet && o.progress_every > 0 &&
        (index + 1) % static_cast<std::size_t>(o.progress_every) == 0) {
      std::cerr << "evfuse detect: " << index + 1 << " frames, " << core.counts().detections
                << " detections, inference " << core.inference().mean_ms << " ms/frame\n";
    }
  }
  if (labels.frames.empty()) {
    std::cerr << "evfuse detect: " << setup->input.description << ": no frames\n";
    return 2;
  }
  if (Status s = write_file_atomically(o.out, io::to_openlabel_json(labels)); !s) {
    std::cerr << "evfuse detect: " << s.error().message << "\n";
    return 1;
  }
  if (Status s = draw.commit(); !s) {
    std::cerr << "evfuse detect: " << s.error().message << "\n";
    return 1;
  }
  json classes_json = json::object();
  for (const auto& [k, v] : per_class) classes_json[k] = v;
  const json summary = {{"model", model},
                        {"config", setup->config.string()},
                        {"input", setup->input.description},
                        {"frames", labels.frames.size()},
                        {"detections", core.counts().detections},
                        {"classes", classes_json},
                        {"letterbox", stage_json(core.letterbox())},
                        {"inference", stage_json(core.inference())},
                        {"decode", stage_json(core.decode())},
                        {"out", o.out},
                        {"draw", o.draw}};
  if (o.json) {
    std::cout << summary.dump(2) << std::endl;
  } else {
    std::printf("%zu frames, %llu detections (%s) -> %s\n", labels.frames.size(),
                static_cast<unsigned long long>(core.counts().detections), model.c_str(),
                o.out.c_str());
    std::printf("mean ms per frame: letterbox %.2f, inference %.2f, decode+NMS %.2f\n",
                core.letterbox().mean_ms, core.inference().mean_ms, core.decode().mean_ms);
  }
  return 0;
}

}  // namespace

void add_detect(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "detect",
      "Detects objects in images or a video with the detector service's code (ONNX YOLO model "
      "or event clusters); writes OpenLABEL 1.0.0 (full_bbox = [x_center, y_center, w, h] px, "
      "type = class, num attribute score; frames keyed by image index in file-name order)");
  auto o = std::make_shared<DetectOptions>();
  cmd->add_option("--model", o->model, "ONNX model (overrides the config's detector.onnx.model)");
  cmd->add_option("--image", o->image, "one image file");
  cmd->add_option("--images", o->images, "a folder of images, taken in sorted file-name order");
  cmd->add_option("--video", o->video, "a video file (frames keyed by index)");
  cmd->add_option("--timestamps", o->timestamps,
                  "CSV frame,t_us (e.g. simulate's rgb_timestamps.csv): each image's t_us in the "
                  "OpenLABEL (default 0)");
  cmd->add_option("--config", o->config,
                  "YAML with a detector: section, e.g. a detector service config (default: the "
                  "installed or source deploy/config/detector_rgb.yaml)");
  auto* conf = cmd->add_option("--conf", o->conf, "score threshold (detector.onnx.conf_threshold)")
                   ->check(CLI::Range(0.0, 1.0));
  auto* iou = cmd->add_option("--iou", o->iou, "NMS IoU threshold (detector.onnx.iou_threshold)")
                  ->check(CLI::Range(0.0, 1.0));
  auto* threads =
      cmd->add_option("--threads", o->threads, "OpenCV DNN threads")->check(CLI::Range(1, 256));
  cmd->add_option("--class-map", o->class_map, "class-map YAML ({classes: [...]})");
  cmd->add_option("--backend", o->backend, "onnx | cluster (default: the config's)")
      ->check(CLI::IsMember({"onnx", "cluster"}));
  cmd->add_option("--out", o->out, "OpenLABEL JSON to write (atomically)")->required();
  cmd->add_option("--draw", o->draw, "folder for annotated PNGs (box, class, score)");
  cmd->add_option("--progress-every", o->progress_every, "frames between progress lines on stderr")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--quiet", o->quiet, "no progress lines");
  cmd->add_flag("--json", o->json, "print the summary as JSON");
  cmd->callback([o, conf, iou, threads, &exit_code] {
    o->has_conf = conf->count() > 0;
    o->has_iou = iou->count() > 0;
    o->has_threads = threads->count() > 0;
    exit_code = run_detect(*o);
  });
}

}  // namespace evfuse::cli
