// evfuse label: a pseudo-labelled dataset from one recording, as the TUMTraf Event paper made
// its dataset: RGB detections >= conf are L-RGB; moving ones, mapped into the event view with
// the calibration, are L-EB; frame triplets (5 ms event frame, RGB, Early Fusion blend) with both
// label sets as OpenLABEL and in the YOLO txt layout, split by scenario, with a quality filter.
// Everything is written into a hidden folder beside --out, renamed to --out at the end.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "evfuse/calib/config.hpp"
#include "evfuse/config/document.hpp"
#include "evfuse/dataset/config.hpp"
#include "evfuse/detect/config.hpp"
#include "evfuse/events/alignment.hpp"
#include "evfuse/fusion/blend.hpp"
#include "evfuse/fusion/config.hpp"
#include "evfuse/io/openlabel.hpp"
#include "evfuse/io/yolo.hpp"
#include "evfuse/vision/config.hpp"
#include "evfuse/vision/frame_source.hpp"
#include "evfuse/vision/motion.hpp"
#include "frame_builder.hpp"
#include "frames_at_stamps.hpp"
#include "params.hpp"

namespace evfuse::cli {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

struct LabelOptions {
  std::string rgb, rgb_timestamps, events, calibration, model, out, config, scenario = "day";
  std::string split;
  float conf = 0;
  bool has_conf = false, json = false, quiet = false;
  int progress_every = 50;
  int threads = 1;
};

/// @brief One RGB frame of the recording.
struct InputFrame {
  std::int64_t index = 0;
  std::string file;  ///< File name in --rgb.
  std::string stem;
  Microseconds t{};
};

/// @brief Everything checked before anything is written.
struct Setup {
  dataset::LabelConfig config;
  dataset::SplitPlan plan;
  cv::Matx33d transform;
  event_frames::Params frames;           ///< Frames at RGB stamps, in the event view.
  events::EventAligner::Params aligner;  ///< The config's alignment (K, distortion) + transform.
  vision::MotionPipeline::Params motion;
  fusion::BlendParams blend;
  std::unique_ptr<detect::Backend> backend;
  std::vector<InputFrame> input;
  cv::Size rgb_size;
  fs::path out, staging;
};

/// @brief What one frame produced.
struct FrameRecord {
  InputFrame frame;
  dataset::FrameLabels labels;
  dataset::FrameQuality quality;
  dataset::Split split = dataset::Split::kTest;
  std::optional<std::string> excluded;
};

fs::path default_label_config() {
  const fs::path installed = fs::path(EVFUSE_INSTALLED_CONFIG_DIR) / "label.yaml";
  if (fs::exists(installed)) return installed;
  return fs::path(EVFUSE_SOURCE_CONFIG_DIR) / "label.yaml";
}

template <class F>
Result<typename std::invoke_result_t<F, const config::Node&>> read_section(const fs::path& file,
                                                                           F read) {
  auto doc = config::Document::open(file);
  if (!doc) return doc.error();
  try {
    return read(doc->root());
  } catch (const config::ConfigError& e) {
    return Error{e.what()};
  }
}

Status first_issue(const config::Issues& issues, const fs::path& file) {
  if (issues.empty()) return {};
  return Error{file.string() + ": key '" + issues.front().key + "': " + issues.front().message};
}

Result<dataset::LabelConfig> load_config(const LabelOptions& o) {
  const fs::path file = o.config.empty() ? default_label_config() : fs::path(o.config);
  auto c = config::load<dataset::LabelConfig>(file);
  if (!c) return c.error();
  if (o.has_conf) c->labels.min_score = o.conf;
  if (!o.split.empty()) c->split = o.split;
  const config::Issues issues = c->validate();
  if (!issues.empty()) {
    const std::string& key = issues.front().key;
    if (key == "label.conf" && o.has_conf) return Error{"--conf: " + issues.front().message};
    if (key == "label.split" && !o.split.empty()) return Error{"--" + issues.front().message};
    return Error{file.string() + ": key '" + key + "': " + issues.front().message};
  }
  return c;
}

Status load_stages(const dataset::LabelConfig& c, const LabelOptions& o, Setup& s) {
  auto frames = config::load<event_frames::Params>(c.event_frames_config);
  if (!frames) return frames.error();
  s.frames = *frames;
  s.frames.accumulation.period = Microseconds(0);
  s.aligner = s.frames.alignment.value_or(events::EventAligner::Params{});
  s.frames.alignment.reset();
  auto motion = read_section(c.motion_config, [](const config::Node& r) {
    return vision::motion_from_yaml(r.section("motion"));
  });
  if (!motion) return motion.error();
  if (Status st = first_issue(motion->validate(), c.motion_config); !st) return st;
  s.motion = *motion;
  auto blend = read_section(c.blend_config, [](const config::Node& r) {
    return fusion::blend_from_yaml(r.section("blend"));
  });
  if (!blend) return blend.error();
  s.blend = *blend;
  auto detector = read_section(c.detector_config, [](const config::Node& r) {
    return detect::detector_from_yaml(r.section("detector"));
  });
  if (!detector) return detector.error();
  detector->backend = detect::DetectorParams::Kind::kOnnx;
  detector->onnx.model = o.model;
  detector->onnx.conf_threshold = c.labels.min_score;
  detector->onnx.threads = o.threads;
  if (Status st = first_issue(detector->validate(), c.detector_config); !st) return st;
  auto backend = detect::make_backend(*detector);
  if (!backend) return Error{"--model " + o.model + ": " + backend.error().message};
  s.backend = std::move(*backend);
  return {};
}

Status load_calibration(const LabelOptions& o, Setup& s) {
  auto t = calib::read_transform_yaml(o.calibration);
  if (!t) return Error{"--calibration " + o.calibration + ": " + t.error().message};
  s.transform = *t;
  if (!(std::abs(cv::determinant(s.transform)) > 1e-12)) {
    return Error{"--calibration " + o.calibration + ": the transform is not invertible"};
  }
  s.aligner.event_size = s.frames.sensor;
  s.aligner.rgb_size = s.rgb_size;
  s.aligner.transform = s.transform;
  const double overlap = dataset::event_view_overlap(s.transform, s.frames.sensor, s.rgb_size);
  if (overlap < s.config.min_calibration_overlap) {
    char text[256];
    std::snprintf(text, sizeof text,
                  ": the transform maps %.1f %% of the %dx%d event view into the %dx%d RGB image "
                  "(at least %.0f %% expected): it does not fit these cameras",
                  100 * overlap, s.frames.sensor.width, s.frames.sensor.height, s.rgb_size.width,
                  s.rgb_size.height, 100 * s.config.min_calibration_overlap);
    return Error{"--calibration " + o.calibration + text};
  }
  if (const auto issues = s.aligner.validate(); !issues.empty()) {
    return Error{"--calibration " + o.calibration + ": " + issues.front().key + ": " +
                 issues.front().message};
  }
  return {};
}

Status list_frames(const LabelOptions& o, Setup& s) {
  std::error_code ec;
  if (!fs::is_directory(o.rgb, ec)) return Error{"--rgb " + o.rgb + ": no such folder"};
  auto stamps = vision::read_frame_stamps(o.rgb_timestamps);
  if (!stamps) return Error{"--rgb-timestamps: " + stamps.error().message};
  if (stamps->empty()) return Error{"--rgb-timestamps " + o.rgb_timestamps + ": no frames"};
  for (std::size_t i = 0; i < stamps->size(); ++i) {
    const auto& st = (*stamps)[i];
    if (!fs::is_regular_file(fs::path(o.rgb) / st.frame, ec)) {
      return Error{"--rgb-timestamps " + o.rgb_timestamps + ": frame " + st.frame + " is not in " +
                   o.rgb};
    }
    s.input.push_back({std::int64_t(i), st.frame, fs::path(st.frame).stem().string(), st.t});
  }
  const cv::Mat first = cv::imread((fs::path(o.rgb) / s.input.front().file).string());
  if (first.empty()) return Error{o.rgb + "/" + s.input.front().file + ": cannot read the image"};
  s.rgb_size = first.size();
  return {};
}

Status check_output(const LabelOptions& o, Setup& s) {
  std::error_code ec;
  s.out = fs::absolute(o.out, ec);
  if (fs::exists(s.out, ec)) return Error{"--out " + o.out + ": exists (choose a new folder)"};
  const fs::path parent = s.out.parent_path();
  if (!fs::is_directory(parent, ec) || access(parent.c_str(), W_OK) != 0) {
    return Error{"--out " + o.out + ": expected a new folder in an existing, writable folder"};
  }
  s.staging =
      parent / ("." + s.out.filename().string() + ".evfuse-label-" + std::to_string(getpid()));
  return {};
}

Result<Setup> prepare(const LabelOptions& o) {
  Setup s;
  if (!dataset::is_scenario(o.scenario)) {
    return Error{"--scenario '" + o.scenario + "': expected day, night-lit or night-dark"};
  }
  auto c = load_config(o);
  if (!c) return c.error();
  s.config = std::move(*c);
  s.plan = dataset::SplitPlan::parse(s.config.split).value();
  std::error_code ec;
  if (!fs::is_regular_file(o.events, ec)) return Error{"--events " + o.events + ": no such file"};
  if (!fs::is_regular_file(o.model, ec)) return Error{"--model " + o.model + ": no such file"};
  if (Status st = list_frames(o, s); !st) return st.error();
  if (Status st = check_output(o, s); !st) return st.error();
  if (Status st = load_stages(s.config, o, s); !st) return st.error();
  if (Status st = load_calibration(o, s); !st) return st.error();
  return s;
}

/// @brief Removes the staging folder unless it was renamed to the output.
class Staging {
 public:
  explicit Staging(fs::path dir) : dir_(std::move(dir)) {}
  ~Staging() {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }
  Staging(const Staging&) = delete;
  Staging& operator=(const Staging&) = delete;
  const fs::path& dir() const { return dir_; }
  Status commit(const fs::path& out) {
    std::error_code ec;
    fs::rename(dir_, out, ec);
    if (ec) return Error{"--out " + out.string() + ": " + ec.message()};
    dir_.clear();
    return {};
  }

 private:
  fs::path dir_;
};

Status make_dirs(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Error{"cannot create " + dir.string() + ": " + ec.message()};
  return {};
}

/// @brief Pass 1: the event_frames service's FrameBuilder (filters, 5 ms window, no alignment)
/// over the whole recording, one event-view PNG per RGB stamp.
Result<std::size_t> render_event_frames(const LabelOptions& o, const Setup& s,
                                        const fs::path& dir) {
  std::map<Microseconds, std::string> stems;
  std::vector<Microseconds> times;
  for (const auto& f : s.input) {
    stems.emplace(f.t, f.stem);
    times.push_back(f.t);
  }
  Status status;
  std::size_t written = 0;
  const event_frames::FrameBuilder::Sink sink = [&](const event_frames::BuiltFrame& f) {
    const auto it = stems.find(f.t);
    if (it == stems.end() || !status) return;
    const fs::path file = dir / (it->second + ".png");
    if (!cv::imwrite(file.string(), f.image)) status = Error{"cannot write " + file.string()};
    if (++written % std::size_t(o.progress_every) == 0 && !o.quiet) {
      std::cerr << "label: event frames " << written << " / " << s.input.size() << std::endl;
    }
  };
  auto r = render_at_stamps(o.events, s.frames, times, sink, [&] { return !status; });
  if (!r) return Error{"--events: " + r.error().message};
  if (!status) return status.error();
  return written;
}

/// @brief Pass 2, one frame: motion, detection, pseudo-labels, the triplet's RGB and blend.
class FrameLabeller {
 public:
  FrameLabeller(const LabelOptions& o, Setup& s, const fs::path& root)
      : o_(o),
        s_(s),
        root_(root),
        motion_(s.motion),
        labeler_(s.config.labels, s.transform, s.frames.sensor),
        aligner_(s.aligner),
        blender_(s.blend) {}

  Result<FrameRecord> process(const InputFrame& f) {
    FrameRecord r{f, {}, {}, dataset::Split::kTest, std::nullopt};
    const fs::path src = fs::path(o_.rgb) / f.file;
    const cv::Mat rgb = cv::imread(src.string(), cv::IMREAD_COLOR);
    if (rgb.empty()) return Error{src.string() + ": cannot read the image"};
    if (rgb.size() != s_.rgb_size) return Error{src.string() + ": size differs from frame 0"};
    const vision::MotionResult& m = motion_.process(rgb);
    r.quality.motion_ready = m.ready;
    const std::vector<Detection> dets = s_.backend->detect(rgb);
    r.labels = labeler_.process(dets, m.ready ? m.mask : cv::Mat());
    r.quality.rgb_labels = r.labels.rgb.size();
    const fs::path event_file = root_ / "frames/event" / (f.stem + ".png");
    const cv::Mat event = cv::imread(event_file.string(), cv::IMREAD_GRAYSCALE);
    r.quality.has_event_frame = !event.empty();
    for (const auto& l : r.labels.eb) {
      r.quality.eb_box_events.push_back(dataset::active_pixels(event, l.box));
    }
    if (Status st = write_triplet(f, src, rgb, event); !st) return st.error();
    return r;
  }

 private:
  Status write_triplet(const InputFrame& f, const fs::path& src, const cv::Mat& rgb,
                       const cv::Mat& event) {
    const fs::path rgb_out = root_ / "frames/rgb" / (f.stem + ".png");
    std::error_code ec;
    if (src.extension() == ".png") {
      fs::copy_file(src, rgb_out, ec);
      if (ec) return Error{"cannot write " + rgb_out.string() + ": " + ec.message()};
    } else if (!cv::imwrite(rgb_out.string(), rgb)) {
      return Error{"cannot write " + rgb_out.string()};
    }
    if (event.empty()) return {};
    aligner_.warp(event, aligned_);
    if (Status st = blender_.process(aligned_, rgb, blended_); !st) return st;
    const fs::path blend_out = root_ / "frames/blend" / (f.stem + ".png");
    if (!cv::imwrite(blend_out.string(), blended_))
      return Error{"cannot write " + blend_out.string()};
    return {};
  }

  const LabelOptions& o_;
  Setup& s_;
  fs::path root_;
  vision::MotionPipeline motion_;
  dataset::PseudoLabeler labeler_;
  events::EventAligner aligner_;
  fusion::Blender blender_;
  cv::Mat aligned_, blended_;
};

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

/// @brief The recording must show moving objects, else L-EB (and the event dataset) is empty.
Status check_motion(const std::vector<FrameRecord>& records, const Setup& s) {
  std::size_t rgb = 0, moving = 0, eb = 0;
  for (const auto& r : records) {
    rgb += r.labels.rgb.size();
    eb += r.labels.eb.size();
    for (const auto& l : r.labels.rgb) moving += l.moving;
  }
  if (rgb == 0) {
    return Error{
        "the RGB detector found no object with score >= " + number(s.config.labels.min_score) +
        " in " + std::to_string(records.size()) + " frames"};
  }
  if (moving == 0 || eb == 0) {
    return Error{"no moving object in the recording: " + std::to_string(rgb) + " L-RGB labels in " +
                 std::to_string(records.size()) + " frames, " + std::to_string(moving) +
                 " moving (motion-mask share >= " + number(s.config.labels.moving_fraction) +
                 "), " + std::to_string(eb) + " in the event view: L-EB would be empty"};
  }
  return {};
}

io::LabelObject to_object(const dataset::PseudoLabel& l, const std::string& uid,
                          const std::string& sensor, const std::string& scenario,
                          const detect::ClassMap& classes) {
  io::LabelObject o;
  o.uid = uid;
  o.type = classes.name(int(l.class_id));
  o.name = o.type + "_" + uid;
  o.box = {l.box.x + 0.5 * l.box.width, l.box.y + 0.5 * l.box.height, l.box.width, l.box.height};
  o.sensor_id = sensor;
  o.moving = l.moving;
  o.occlusion = "UNKNOWN";  // a detection does not know how much of the object is hidden
  o.score = l.score;
  o.attributes["scenario"] = scenario;
  o.numbers["motion_fraction"] = l.motion_fraction;
  return o;
}

std::string uid_of(std::int64_t frame, std::size_t k) {
  char uid[48];
  std::snprintf(uid, sizeof uid, "%06lld_%03zu", static_cast<long long>(frame), k);
  return uid;
}

io::LabelFile label_file(const std::vector<FrameRecord>& records, bool eb, const Setup& s,
                         const LabelOptions& o) {
  io::LabelFile file;
  file.annotator = "evfuse label";
  file.comment = eb ? "L-EB: moving L-RGB objects mapped into the event view with " + o.calibration
                    : "L-RGB: RGB detections with score >= " + number(s.config.labels.min_score) +
                          " (" + o.model + ")";
  file.coordinate_frame = eb ? "event_pixels" : "rgb_pixels";
  file.sensor_id = eb ? "event" : "rgb";
  file.image_width = eb ? s.frames.sensor.width : s.rgb_size.width;
  file.image_height = eb ? s.frames.sensor.height : s.rgb_size.height;
  const auto& classes = s.backend->classes();
  for (const auto& r : records) {
    if (r.excluded) continue;
    io::LabelFrame f;
    f.index = r.frame.index;
    f.t = r.frame.t;
    f.image_file_name = "frames/" + std::string(eb ? "event/" : "rgb/") + r.frame.stem + ".png";
    f.properties["scenario"] = o.scenario;
    f.properties["split"] = dataset::split_name(r.split);
    const auto& labels = eb ? r.labels.eb : r.labels.rgb;
    for (std::size_t k = 0; k < labels.size(); ++k) {
      const std::size_t rgb_k = eb ? labels[k].rgb_index : k;
      io::LabelObject obj =
          to_object(labels[k], uid_of(f.index, rgb_k), file.sensor_id, o.scenario, classes);
      if (eb) obj.numbers["event_pixels"] = r.quality.eb_box_events[k];
      f.objects.push_back(std::move(obj));
    }
    file.frames.push_back(std::move(f));
  }
  return file;
}

/// @brief A YOLO training set: which frames, which labels, which size.
struct YoloSet {
  const char* name;
  const char* frames;  ///< Folder under frames/.
  bool event_labels;   ///< L-EB (event view) instead of L-RGB.
  bool moving_only;    ///< L-RGB's moving objects only (L-EB in the RGB view).
  const char* about;
};

constexpr YoloSet kYoloSets[] = {
    {"eb", "event", true, false, "event frames (event view) with L-EB"},
    {"rgb", "rgb", false, false, "RGB frames with L-RGB"},
    {"ef1", "blend", false, true, "blended frames with L-EB (its moving objects in RGB pixels)"},
    {"ef2", "blend", false, false, "blended frames with L-RGB"},
};

std::vector<io::YoloBox> yolo_boxes(const FrameRecord& r, const YoloSet& set, cv::Size size) {
  std::vector<io::YoloBox> out;
  const auto& labels = set.event_labels ? r.labels.eb : r.labels.rgb;
  for (const auto& l : labels) {
    if (set.moving_only && !l.moving) continue;
    const double w = size.width, h = size.height;
    const auto clamp01 = [](double v) { return std::clamp(v, 0.0, 1.0); };
    out.push_back({int(l.class_id), clamp01((l.box.x + 0.5 * l.box.width) / w),
                   clamp01((l.box.y + 0.5 * l.box.height) / h), clamp01(l.box.width / w),
                   clamp01(l.box.height / h)});
  }
  return out;
}

Status write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
  out.close();
  if (!out) return Error{"cannot write " + file.string()};
  return {};
}

Status link_or_copy(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::create_hard_link(from, to, ec);
  if (ec) fs::copy_file(from, to, ec);
  if (ec) return Error{"cannot write " + to.string() + ": " + ec.message()};
  return {};
}

Status write_yolo_set(const YoloSet& set, const std::vector<FrameRecord>& records, const Setup& s,
                      const fs::path& root) {
  const fs::path base = root / "yolo" / set.name;
  const cv::Size size =
      set.event_labels ? cv::Size(s.frames.sensor.width, s.frames.sensor.height) : s.rgb_size;
  std::map<std::string, std::size_t> per_split;
  for (const auto& r : records) {
    if (r.excluded) continue;
    const std::string split = dataset::split_name(r.split);
    if (per_split[split]++ == 0) {
      if (Status st = make_dirs(base / "images" / split); !st) return st;
      if (Status st = make_dirs(base / "labels" / split); !st) return st;
    }
    const std::string png = r.frame.stem + ".png";
    if (Status st = link_or_copy(root / "frames" / set.frames / png, base / "images" / split / png);
        !st)
      return st;
    const auto txt = io::to_yolo_txt(yolo_boxes(r, set, size));
    if (Status st = write_text(base / "labels" / split / (r.frame.stem + ".txt"), txt); !st)
      return st;
  }
  std::string yaml = "# " + std::string(set.about) +
                     " (evfuse label)\npath: " + (s.out / "yolo" / set.name).string() + "\n";
  for (const char* split : {"train", "val", "test"}) {
    if (per_split.count(split)) yaml += std::string(split) + ": images/" + split + "\n";
  }
  yaml += "names:\n";
  const auto& names = s.backend->classes().names;
  for (std::size_t i = 0; i < names.size(); ++i)
    yaml += "  " + std::to_string(i) + ": " + names[i] + "\n";
  return write_text(base / "data.yaml", yaml);
}

json class_counts(const std::vector<FrameRecord>& records, const std::string& split, bool eb,
                  const detect::ClassMap& classes) {
  std::map<std::string, std::size_t> counts;
  for (const auto& r : records) {
    if (r.excluded || dataset::split_name(r.split) != split) continue;
    for (const auto& l : eb ? r.labels.eb : r.labels.rgb) ++counts[classes.name(int(l.class_id))];
  }
  json out = json::object();
  for (const auto& [name, n] : counts) out[name] = n;
  return out;
}

json manifest(const std::vector<FrameRecord>& records, const Setup& s, const LabelOptions& o) {
  const auto& classes = s.backend->classes();
  json splits = json::object();
  for (const char* split : {"train", "val", "test"}) {
    const auto n = std::count_if(records.begin(), records.end(), [&](const FrameRecord& r) {
      return !r.excluded && dataset::split_name(r.split) == std::string(split);
    });
    if (n == 0) continue;
    splits[split] = {{"frames", n},
                     {"l_rgb", class_counts(records, split, false, classes)},
                     {"l_eb", class_counts(records, split, true, classes)}};
  }
  json excluded = json::array();
  for (const auto& r : records) {
    if (r.excluded) {
      excluded.push_back({{"frame", r.frame.file},
                          {"index", r.frame.index},
                          {"t_us", r.frame.t.count()},
                          {"reason", *r.excluded}});
    }
  }
  const auto& c = s.config;
  return {{"format", "evfuse.dataset.v1"},
          {"scenario", o.scenario},
          {"inputs",
           {{"rgb", o.rgb},
            {"rgb_timestamps", o.rgb_timestamps},
            {"events", o.events},
            {"calibration", o.calibration},
            {"model", o.model},
            {"detector", s.backend->describe()}}},
          {"settings",
           {{"conf", c.labels.min_score},
            {"moving_fraction", c.labels.moving_fraction},
            {"min_visible_fraction", c.labels.min_visible_fraction},
            {"split", c.split},
            {"blend_alpha", s.blend.alpha},
            {"quality",
             {{"min_box_events", c.quality.min_box_events},
              {"max_empty_share", c.quality.max_empty_share},
              {"count_window", c.quality.count_window},
              {"max_count_jump", c.quality.max_count_jump},
              {"max_count_jump_ratio", c.quality.max_count_jump_ratio}}}}},
          {"classes", classes.names},
          {"rgb_size", {s.rgb_size.width, s.rgb_size.height}},
          {"event_size", {s.frames.sensor.width, s.frames.sensor.height}},
          {"frames",
           {{"total", records.size()},
            {"kept", records.size() - excluded.size()},
            {"excluded", excluded.size()}}},
          {"splits", splits},
          {"excluded", excluded},
          {"files",
           {{"labels_rgb", "labels_rgb.json"},
            {"labels_eb", "labels_eb.json"},
            {"triplets", "frames.csv"},
            {"yolo", {"yolo/eb", "yolo/rgb", "yolo/ef1", "yolo/ef2"}}}}};
}

Status remove_excluded(const std::vector<FrameRecord>& records, const fs::path& root) {
  std::error_code ec;
  for (const auto& r : records) {
    if (!r.excluded) continue;
    for (const char* kind : {"event", "rgb", "blend"}) {
      fs::remove(root / "frames" / kind / (r.frame.stem + ".png"), ec);
      if (ec) return Error{"cannot remove an excluded frame: " + ec.message()};
    }
  }
  return {};
}

std::string triplets_csv(const std::vector<FrameRecord>& records, const std::string& scenario) {
  std::string csv = "frame,index,t_us,split,scenario,event,rgb,blend\n";
  for (const auto& r : records) {
    if (r.excluded) continue;
    const std::string png = r.frame.stem + ".png";
    csv += r.frame.stem + "," + std::to_string(r.frame.index) + "," +
           std::to_string(r.frame.t.count()) + "," + dataset::split_name(r.split) + "," + scenario +
           ",frames/event/" + png + ",frames/rgb/" + png + ",frames/blend/" + png + "\n";
  }
  return csv;
}

Status write_outputs(const std::vector<FrameRecord>& records, const Setup& s, const LabelOptions& o,
                     const fs::path& root, const json& summary) {
  if (Status st = remove_excluded(records, root); !st) return st;
  if (Status st = io::write_openlabel(root / "labels_rgb.json", label_file(records, false, s, o));
      !st)
    return st;
  if (Status st = io::write_openlabel(root / "labels_eb.json", label_file(records, true, s, o));
      !st)
    return st;
  if (Status st = write_text(root / "frames.csv", triplets_csv(records, o.scenario)); !st)
    return st;
  for (const YoloSet& set : kYoloSets) {
    if (Status st = write_yolo_set(set, records, s, root); !st) return st;
  }
  std::string classes;
  for (const auto& n : s.backend->classes().names) classes += n + "\n";
  if (Status st = write_text(root / "yolo/classes.txt", classes); !st) return st;
  return write_text(root / "manifest.json", summary.dump(2) + "\n");
}

Result<std::vector<FrameRecord>> label_frames(const LabelOptions& o, Setup& s,
                                              const fs::path& root) {
  FrameLabeller labeller(o, s, root);
  std::vector<FrameRecord> records;
  for (const auto& f : s.input) {
    auto r = labeller.process(f);
    if (!r) return r.error();
    records.push_back(std::move(*r));
    if (!o.quiet && records.size() % std::size_t(o.progress_every) == 0) {
      std::cerr << "label: " << records.size() << " / " << s.input.size() << " frames" << std::endl;
    }
  }
  std::vector<dataset::FrameQuality> quality;
  for (const auto& r : records) quality.push_back(r.quality);
  const auto verdicts = dataset::QualityFilter(s.config.quality).process(quality);
  const auto splits = s.plan.assign(o.scenario, records.size());
  for (std::size_t i = 0; i < records.size(); ++i) {
    records[i].excluded = verdicts[i];
    records[i].split = splits[i];
  }
  return records;
}

int fail(const std::string& message) {
  std::cerr << "evfuse label: " << message << "\n";
  return 2;
}

int run_label(const LabelOptions& o) {
  auto setup = prepare(o);
  if (!setup) return fail(setup.error().message);
  Setup& s = *setup;
  cv::setNumThreads(o.threads);
  Staging staging(s.staging);
  for (const char* kind : {"event", "rgb", "blend"}) {
    if (Status st = make_dirs(staging.dir() / "frames" / kind); !st)
      return fail(st.error().message);
  }
  auto events = render_event_frames(o, s, staging.dir() / "frames/event");
  if (!events) return fail(events.error().message);
  auto records = label_frames(o, s, staging.dir());
  if (!records) return fail(records.error().message);
  if (Status st = check_motion(*records, s); !st) return fail(st.error().message);
  const json summary = manifest(*records, s, o);
  if (summary["frames"]["kept"] == 0) {
    return fail("every frame was excluded by the quality filter, e.g. frame " +
                std::string(summary["excluded"][0]["frame"]) + ": " +
                std::string(summary["excluded"][0]["reason"]));
  }
  if (Status st = write_outputs(*records, s, o, staging.dir(), summary); !st)
    return fail(st.error().message);
  if (Status st = staging.commit(s.out); !st) return fail(st.error().message);
  if (o.json) {
    std::cout << json{{"out", s.out.string()},
                      {"frames", summary["frames"]},
                      {"splits", summary["splits"]}}
                     .dump()
              << std::endl;
  } else {
    std::cout << "wrote " << o.out << ": " << summary["frames"]["kept"].get<std::size_t>() << " of "
              << records->size() << " frames (" << summary["frames"]["excluded"].get<std::size_t>()
              << " excluded, see manifest.json), " << events.value() << " event frames\n";
  }
  return 0;
}

}  // namespace

void add_label(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "label",
      "A pseudo-labelled dataset from one recording (the TUMTraf Event paper's method): L-RGB "
      "from the RGB detector, L-EB = its moving objects in the event view, frame triplets "
      "(event, RGB, blend), OpenLABEL + YOLO txt, splits and a quality filter");
  auto o = std::make_shared<LabelOptions>();
  cmd->footer(
      "Output (written beside --out, renamed at the end; nothing is left on failure): "
      "frames/{event,rgb,blend}/<frame>.png, frames.csv, labels_rgb.json, labels_eb.json "
      "(OpenLABEL 1.0.0), yolo/{eb,rgb,ef1,ef2}/{images,labels}/<split>/ + data.yaml, "
      "yolo/classes.txt, manifest.json (counts per class and split, excluded frames and why). "
      "Exit 2 on bad input.");
  cmd->add_option("--rgb", o->rgb, "folder of RGB frames")->required();
  cmd->add_option("--rgb-timestamps", o->rgb_timestamps,
                  "CSV frame,t_us naming every frame (t on the events' time base)")
      ->required();
  cmd->add_option("--events", o->events, "event recording (RAW EVT 2/2.1/3, DAT, text)")
      ->required();
  cmd->add_option("--calibration", o->calibration,
                  "YAML with transform (event px -> RGB px), e.g. from evfuse calibrate")
      ->required();
  cmd->add_option("--model", o->model, "RGB detector ONNX (e.g. deploy/models/rgb.onnx)")
      ->required();
  cmd->add_option("--out", o->out, "dataset folder to create (must not exist)")->required();
  cmd->add_option("--conf", o->conf, "L-RGB confidence (default label.conf: 0.80)")
      ->each([o](const std::string&) { o->has_conf = true; });
  cmd->add_option("--split", o->split,
                  "SCENARIO:SPLIT=SHARE,...[;...] (default label.split: day:train=0.8,val=0.2; "
                  "other scenarios: test)");
  cmd->add_option("--scenario", o->scenario, "day | night-lit | night-dark (default day)");
  cmd->add_option("--config", o->config,
                  "label YAML (default: the installed or source deploy/config/label.yaml)");
  cmd->add_option("--threads", o->threads, "OpenCV threads (default 1)")->check(CLI::Range(1, 64));
  cmd->add_option("--progress-every", o->progress_every, "frames between progress lines")
      ->check(CLI::Range(1, 1000000));
  cmd->add_flag("--json", o->json, "print a JSON summary");
  cmd->add_flag("--quiet", o->quiet, "no progress on stderr");
  cmd->callback([o, &exit_code] { exit_code = run_label(*o); });
}

}  // namespace evfuse::cli
