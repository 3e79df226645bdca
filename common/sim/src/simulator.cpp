#include "evfuse/sim/simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "evfuse/sim/raster.hpp"
#include "evfuse/sim/renderer.hpp"
#include "output.hpp"

namespace evfuse::sim {

namespace {

using Poly = std::vector<cv::Point2d>;

/// Per-scene camera settings.
struct SceneLook {
  double exposure_ms;
  double gain;
  double background_rate_hz;
  cv::Vec3f tint;  // white balance of the RGB camera (B, G, R)
};

SceneLook look(Illumination i) {
  switch (i) {
    case Illumination::kNightLit:
      return {10, 1.6, 0.2, {0.75f, 0.95f, 1.15f}};
    case Illumination::kNightDark:
      return {16, 4.0, 0.5, {1.0f, 1.0f, 1.0f}};
    case Illumination::kDay:
      break;
  }
  return {4, 1.2, 0.05, {1.0f, 1.0f, 1.0f}};
}

constexpr double kFullWell = 3000;  // photo-electrons at intensity 1 (shot noise)
constexpr double kReadNoise = 0.0015;

std::string issues_text(const config::Issues& issues) {
  std::string s;
  for (const auto& i : issues) s += (s.empty() ? "" : "; ") + ("--" + i.key + ": " + i.message);
  return s;
}

std::vector<std::uint8_t> gamma_lut() {
  std::vector<std::uint8_t> lut(16385);
  for (std::size_t i = 0; i < lut.size(); ++i) {
    const double v = static_cast<double>(i) / 16384.0;
    lut[i] = static_cast<std::uint8_t>(std::lround(255.0 * std::pow(v, 1 / 2.2)));
  }
  return lut;
}

/// The RGB camera: exposure (motion blur by sub-samples), gain, noise, white balance, gamma.
class RgbCamera {
 public:
  RgbCamera(const Scene& scene, const SimParams& p, const Mat3& world_to_rgb)
      : scene_(scene),
        renderer_(scene, {world_to_rgb, p.rgb_size, 3}),
        look_(look(p.scene.illumination)),
        noise_(p.noise),
        seed_(p.scene.seed),
        lut_(gamma_lut()),
        px_per_cm_(0.32 * p.rgb_size.width / 1920.0) {
    exposure_s_ = (p.exposure_ms > 0 ? p.exposure_ms : look_.exposure_ms) * 1e-3;
    exposure_s_ = std::min(exposure_s_, 0.9 / p.rgb_fps);
  }

  /// Frame centred on t with the camera shifted by `shake`.
  cv::Mat capture(double t, cv::Point2d shake, int index) {
    const int k = subsamples(t);
    sum_.create(renderer_.view().size, CV_32FC3);
    sum_.setTo(0);
    for (int i = 0; i < k; ++i) {
      const double ts = t + exposure_s_ * ((i + 0.5) / k - 0.5);
      renderer_.render(ts, shake, sample_);
      sum_ += sample_;
    }
    return develop(1.0 / k, index);
  }

  const Renderer& renderer() const { return renderer_; }

 private:
  int subsamples(double t) const {
    double v = 0;
    for (const auto& o : scene_.objects) v = std::max(v, o.motion.speed_at(t));
    const double blur_px = v * px_per_cm_ * exposure_s_;
    return std::clamp(static_cast<int>(std::ceil(blur_px / 0.75)), 1, 8);
  }

  cv::Mat develop(double scale, int index) {
    cv::Mat noise(sum_.size(), CV_32FC3, cv::Scalar::all(0));
    if (noise_) {
      cv::RNG rng(seed_ * 1000003ULL + static_cast<std::uint64_t>(index) + 17);
      rng.fill(noise, cv::RNG::NORMAL, 0, 1);
    }
    cv::Mat out(sum_.size(), CV_8UC3);
    const auto gain = static_cast<float>(look_.gain);
    const float s = static_cast<float>(scale);
    for (int y = 0; y < sum_.rows; ++y) {
      const float* in = sum_.ptr<float>(y);
      const float* n = noise.ptr<float>(y);
      auto* o = out.ptr<std::uint8_t>(y);
      for (int x = 0; x < sum_.cols * 3; ++x) {
        const float i = std::max(0.f, in[x] * s);
        const float sigma = std::sqrt(i / static_cast<float>(kFullWell) +
                                      static_cast<float>(kReadNoise * kReadNoise));
        const float v = gain * look_.tint[x % 3] * (i + sigma * n[x]);
        o[x] = lut_[static_cast<std::size_t>(std::clamp(v, 0.f, 1.f) * 16384.f)];
      }
    }
    return out;
  }

  const Scene& scene_;
  Renderer renderer_;
  SceneLook look_;
  bool noise_;
  std::uint64_t seed_;
  std::vector<std::uint8_t> lut_;
  double px_per_cm_;
  double exposure_s_ = 0.004;
  cv::Mat sum_, sample_;
};

cv::Point2d shake_at(double t, double amplitude, std::uint64_t seed) {
  if (amplitude <= 0) return {0, 0};
  const double p = static_cast<double>(seed % 1000) * 0.01;
  const double w = 2 * CV_PI;
  return {amplitude * (0.7 * std::sin(w * 1.3 * t + p) + 0.3 * std::sin(w * 3.1 * t + 2 * p)),
          amplitude * (0.7 * std::sin(w * 1.1 * t + 3 * p) + 0.3 * std::sin(w * 2.7 * t + p))};
}

struct Bounds {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  explicit Bounds(const Poly& p) {
    for (const auto& q : p) {
      x0 = std::min(x0, q.x);
      y0 = std::min(y0, q.y);
      x1 = std::max(x1, q.x);
      y1 = std::max(y1, q.y);
    }
  }
  bool overlaps(const Bounds& o) const {
    return x0 <= o.x1 && o.x0 <= x1 && y0 <= o.y1 && o.y0 <= y1;
  }
};

/// Hidden fraction of the in-image part of object `index`'s footprint.
double occlusion_ratio(const Scene& s, std::size_t index, double t, const Mat3& h, cv::Size size) {
  const Poly fp = geometry::apply(h, s.objects[index].footprint(t));
  const ConvexEdges e(fp, size);
  if (e.count == 0 || e.bounds.empty()) return 0;
  const cv::Rect r = e.bounds;
  std::vector<float> mask(static_cast<std::size_t>(r.area()), 0.f);
  auto at = [&](int x, int y) -> float& {
    return mask[static_cast<std::size_t>(y - r.y) * static_cast<std::size_t>(r.width) +
                static_cast<std::size_t>(x - r.x)];
  };
  rasterize(fp, size, [&](int x, int y, float a) { at(x, y) = a; });
  double full = 0;
  for (float v : mask) full += v;
  if (full <= 0) return 0;
  const Bounds mine(fp);
  auto occlude = [&](const Poly& world) {
    const Poly img = geometry::apply(h, world);
    if (!Bounds(img).overlaps(mine)) return;
    rasterize(img, size, [&](int x, int y, float a) {
      if (r.contains({x, y})) at(x, y) *= 1 - a;
    });
  };
  for (std::size_t j = index + 1; j < s.objects.size(); ++j) occlude(s.objects[j].footprint(t));
  for (const auto& w : s.wigglers) occlude(w.polygons(t, s.params.wiggle)[0]);
  double visible = 0;
  for (float v : mask) visible += v;
  return std::clamp(1 - visible / full, 0.0, 1.0);
}

std::string object_name(const SceneObject& o) {
  std::ostringstream n;
  n << class_name(o.cls) << "_" << std::setw(3) << std::setfill('0') << o.id;
  return n.str();
}

/// Labels of one frame: objects whose box has at least 20 % of its area in the image.
std::vector<io::LabelObject> label_objects(const Scene& s, double t, const Mat3& h, cv::Size size,
                                           bool moving_only, const std::string& sensor_id) {
  std::vector<io::LabelObject> out;
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const SceneObject& o = s.objects[i];
    const bool moving = o.moving_at(t);
    if (moving_only && !moving) continue;
    const Bounds b(geometry::apply(h, o.footprint(t)));
    const double x0 = std::max(b.x0, -0.5), x1 = std::min(b.x1, size.width - 0.5);
    const double y0 = std::max(b.y0, -0.5), y1 = std::min(b.y1, size.height - 0.5);
    if (x1 - x0 < 1 || y1 - y0 < 1) continue;
    if ((x1 - x0) * (y1 - y0) < 0.2 * (b.x1 - b.x0) * (b.y1 - b.y0)) continue;
    io::LabelObject l;
    l.uid = std::to_string(o.id);
    l.name = object_name(o);
    l.type = std::string(class_name(o.cls));
    l.box = {(x0 + x1) / 2, (y0 + y1) / 2, x1 - x0, y1 - y0};
    l.sensor_id = sensor_id;
    l.moving = moving;
    l.occlusion_ratio = occlusion_ratio(s, i, t, h, size);
    l.occlusion = io::occlusion_level(l.occlusion_ratio);
    out.push_back(l);
  }
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return std::stoi(a.uid) < std::stoi(b.uid); });
  return out;
}

io::LabelFile label_file(const SimParams& p, bool event_view) {
  io::LabelFile f;
  f.annotator = "evfuse simulate (ground truth)";
  f.sensor_id = event_view ? "sim_event_camera" : "sim_rgb_camera";
  f.coordinate_frame = event_view ? "event_pixels" : "rgb_pixels";
  f.image_width = event_view ? p.event_size.width : p.rgb_size.width;
  f.image_height = event_view ? p.event_size.height : p.rgb_size.height;
  std::ostringstream c;
  c << "evfuse simulate, scene " << to_string(p.scene.illumination) << ", seed " << p.scene.seed
    << ". ";
  if (event_view) {
    c << "L-EB: only moving objects (speed >= " << kMovingSpeed
      << " cm/s), boxes in event-camera pixels (calibration_gt.yaml maps them to RGB pixels), "
         "footprint of each object at the RGB frame time t; the matching event frame is the "
         "window centred on t.";
  } else {
    c << "L-RGB: every object in view of the RGB camera (moving, standing and parked), boxes "
         "in RGB pixels of the frame (camera shake included), footprint at the frame time.";
  }
  f.comment = c.str();
  return f;
}

/// Summary counts of the scene's objects.
void count_objects(const Scene& s, SimSummary& out) {
  for (const auto& o : s.objects) {
    if (o.parked) {
      ++out.parked_vehicles;
    } else if (o.motion.start_s < 0) {
      ++out.moving_objects;
    } else {
      ++out.standing_objects;
    }
  }
}

/// Every piece of one simulation run.
class Run {
 public:
  Run(const SimParams& p, const std::filesystem::path& dir, const Progress& progress)
      : p_(p),
        dir_(dir),
        progress_(progress),
        scene_(Scene::generate(p.scene)),
        h_rgb_(default_world_to_rgb(p.rgb_size)),
        t_ev_(p.event_to_rgb()),
        h_ev_(t_ev_.inv() * h_rgb_),
        rgb_(scene_, p, h_rgb_),
        ev_(scene_, {h_ev_, p.event_size, 1}),
        gen_(sensor_params(p), p.scene.seed * 0x2545F4914F6CDD1DULL + 99),
        frames_(std::max(1, static_cast<int>(std::floor(p.scene.duration_s * p.rgb_fps + 1e-9)))),
        t_end_(kFirstFrameUs +
               Microseconds{static_cast<std::int64_t>(std::llround(p.scene.duration_s * 1e6))}),
        stats_(Microseconds{0}, t_end_),
        labels_rgb_(label_file(p, false)),
        labels_eb_(label_file(p, true)) {}

  Result<SimSummary> execute() {
    if (Status s = writer_.open(dir_ / "events.raw", gen_.params().sensor, header()); !s)
      return s.error();
    gallery_t_ = frame_time(frames_ / 2);
    cv::Mat img;
    ev_.render(0, {0, 0}, img);
    gen_.reset(img, Microseconds{0});
    int next_frame = 0;
    const auto step = p_.event_step;
    const auto steps = t_end_.count() / step.count();
    for (std::int64_t k = 1; k <= steps; ++k) {
      const Microseconds t = step * k;
      while (next_frame < frames_ && frame_time(next_frame) <= t) {
        if (Status s = frame(next_frame++); !s) return s.error();
      }
      if (Status s = event_step(t, img); !s) return s.error();
      report(k, steps);
    }
    while (next_frame < frames_) {
      if (Status s = frame(next_frame++); !s) return s.error();
    }
    return finish();
  }

 private:
  static EventGenerator::Params sensor_params(const SimParams& p) {
    EventGenerator::Params s = p.sensor;
    s.sensor = {static_cast<std::uint16_t>(p.event_size.width),
                static_cast<std::uint16_t>(p.event_size.height)};
    s.background_rate_hz = p.background_rate_hz >= 0
                               ? p.background_rate_hz
                               : look(p.scene.illumination).background_rate_hz;
    if (!p.noise) {
      s.background_rate_hz = 0;
      s.hot_pixel_fraction = 0;
    }
    return s;
  }

  std::vector<std::pair<std::string, std::string>> header() const {
    return {{"generator", "evfuse simulate"},
            {"scene", std::string(to_string(p_.scene.illumination))},
            {"seed", std::to_string(p_.scene.seed)},
            {"time_base", "microseconds, same origin as rgb_timestamps.csv"}};
  }

  Microseconds frame_time(int i) const {
    return kFirstFrameUs +
           Microseconds{static_cast<std::int64_t>(std::llround(i * 1e6 / p_.rgb_fps))};
  }

  Status event_step(Microseconds t, cv::Mat& img) {
    ev_.render(static_cast<double>(t.count()) * 1e-6, {0, 0}, img);
    events_.clear();
    gen_.process(img, t, events_);
    stats_.add(events_);
    if (p_.gallery) {
      for (const Event& e : events_) {
        if (e.t >= gallery_t_ - Microseconds{2500} && e.t < gallery_t_ + Microseconds{2500})
          gallery_events_.push_back(e);
      }
    }
    return writer_.write(events_);
  }

  Status frame(int i) {
    const Microseconds t = frame_time(i);
    const double ts = static_cast<double>(t.count()) * 1e-6;
    const cv::Point2d shake = shake_at(ts, p_.shake_px, p_.scene.seed);
    const cv::Mat image = rgb_.capture(ts, shake, i);
    const std::string name = detail::frame_name(i);
    if (!cv::imwrite((dir_ / "rgb" / name).string(), image, {cv::IMWRITE_PNG_COMPRESSION, 1}))
      return Error{"cannot write " + (dir_ / "rgb" / name).string()};
    timestamps_.emplace_back(name, t.count());
    shakes_.push_back(shake);
    const Mat3 h = rgb_.renderer().world_to_image(shake);
    const std::map<std::string, std::string> props{
        {"scenario", std::string(to_string(p_.scene.illumination))}};
    io::LabelFrame fr{
        i,     t,   name, label_objects(scene_, ts, h, p_.rgb_size, false, labels_rgb_.sensor_id),
        props, true};
    io::LabelFrame fe{
        i,     t,
        name,  label_objects(scene_, ts, h_ev_, p_.event_size, true, labels_eb_.sensor_id),
        props, true};
    summary_.rgb_boxes += fr.objects.size();
    summary_.eb_boxes += fe.objects.size();
    if (p_.gallery && t == gallery_t_) {
      gallery_rgb_ = image;
      for (const auto& o : fr.objects) {
        if (o.moving) gallery_boxes_.push_back(o.box);
      }
    }
    labels_rgb_.frames.push_back(std::move(fr));
    labels_eb_.frames.push_back(std::move(fe));
    return {};
  }

  void report(std::int64_t k, std::int64_t steps) {
    if (!progress_) return;
    const std::int64_t every = std::max<std::int64_t>(1, steps / 20);
    if (k % every != 0 && k != steps) return;
    std::ostringstream s;
    s << "t " << std::fixed << std::setprecision(2)
      << static_cast<double>(k) / static_cast<double>(steps) * p_.scene.duration_s << " / "
      << p_.scene.duration_s << " s, " << stats_.finish().events << " events, "
      << timestamps_.size() << " / " << frames_ << " frames";
    progress_(static_cast<double>(k) / static_cast<double>(steps), s.str());
  }

  Result<SimSummary> finish() {
    if (Status s = writer_.close(); !s) return s.error();
    if (Status s = detail::write_timestamps(dir_ / "rgb_timestamps.csv", timestamps_); !s)
      return s.error();
    summary_.files = {"rgb/",
                      "rgb_timestamps.csv",
                      "events.raw",
                      "calibration_gt.yaml",
                      "labels_rgb.json",
                      "labels_eb.json"};
    if (p_.shake_px > 0) {
      std::ofstream out(dir_ / "rgb_shake.csv", std::ios::trunc);
      out << "frame,dx_px,dy_px\n" << std::setprecision(9);
      for (std::size_t i = 0; i < shakes_.size(); ++i)
        out << timestamps_[i].first << "," << shakes_[i].x << "," << shakes_[i].y << "\n";
      if (!out) return Error{"cannot write " + (dir_ / "rgb_shake.csv").string()};
      summary_.files.push_back("rgb_shake.csv");
    }
    detail::CalibrationInfo info{t_ev_, p_.model, p_.event_size, p_.rgb_size, "simulated scene",
                                 {},    {}};
    info.extra_matrices = {{"world_to_rgb", h_rgb_}, {"world_to_event", h_ev_}};
    info.extra_values = {
        {"world_unit", "cm"},
        {"rgb_shake_amplitude_px", std::to_string(p_.shake_px)},
        {"rgb_shake_note",
         "\"frames are shifted by rgb_shake.csv; transform is the unshaken rig\""}};
    if (Status s = detail::write_calibration(dir_ / "calibration_gt.yaml", info); !s)
      return s.error();
    if (Status s = io::write_openlabel(dir_ / "labels_rgb.json", labels_rgb_); !s) return s.error();
    if (Status s = io::write_openlabel(dir_ / "labels_eb.json", labels_eb_); !s) return s.error();
    if (p_.gallery && !gallery_rgb_.empty()) {
      if (Status s = detail::write_gallery(
              dir_ / "gallery", std::string(to_string(p_.scene.illumination)), gallery_rgb_,
              gallery_events_, p_.event_size, t_ev_, gallery_boxes_);
          !s)
        return s.error();
      summary_.files.push_back("gallery/");
    }
    summary_.frames = frames_;
    summary_.events = stats_.finish();
    summary_.transform = t_ev_;
    count_objects(scene_, summary_);
    return summary_;
  }

  const SimParams& p_;
  std::filesystem::path dir_;
  const Progress& progress_;
  Scene scene_;
  Mat3 h_rgb_, t_ev_, h_ev_;
  RgbCamera rgb_;
  Renderer ev_;
  EventGenerator gen_;
  int frames_;
  Microseconds t_end_;
  EventStatsAccumulator stats_;
  io::LabelFile labels_rgb_, labels_eb_;
  detail::EventFileWriter writer_;
  std::vector<Event> events_;
  std::vector<std::pair<std::string, std::int64_t>> timestamps_;
  std::vector<cv::Point2d> shakes_;
  SimSummary summary_;
  Microseconds gallery_t_{0};
  cv::Mat gallery_rgb_;
  std::vector<Event> gallery_events_;
  std::vector<io::LabelBox> gallery_boxes_;
};

}  // namespace

config::Issues SimParams::validate() const {
  config::Issues issues = scene.validate();
  if (rgb_size.width < 16 || rgb_size.height < 16 || rgb_size.width > 4096 ||
      rgb_size.height > 4096)
    issues.push_back({"rgb-size", "expected 16..4096 pixels per side"});
  if (!(rgb_fps >= 1 && rgb_fps <= 240)) issues.push_back({"rgb-fps", "expected 1..240 Hz"});
  if (!(exposure_ms >= 0 && exposure_ms <= 1000))
    issues.push_back({"exposure-ms", "expected 0 (per scene) or up to 1000 ms"});
  if (event_size.width < 16 || event_size.height < 16 || event_size.width > 2047 ||
      event_size.height > 2047)
    issues.push_back({"event-size", "expected 16..2047 pixels per side (EVT 3.0 addresses)"});
  if (event_step.count() < 50 || event_step.count() > 10'000)
    issues.push_back({"event-step-us", "expected 50..10000 us"});
  if (!(shake_px >= 0 && shake_px <= 50)) issues.push_back({"shake", "expected 0..50 px"});
  if (!(background_rate_hz < 0 || background_rate_hz <= 100))
    issues.push_back({"noise-rate", "expected <= 100 Hz per pixel"});
  EventGenerator::Params s = sensor;
  s.sensor = {static_cast<std::uint16_t>(std::clamp(event_size.width, 1, 2047)),
              static_cast<std::uint16_t>(std::clamp(event_size.height, 1, 2047))};
  for (auto& i : s.validate()) issues.push_back(i);
  if (transform) {
    if (Status st = geometry::check_transform(*transform, model, event_size); !st)
      issues.push_back({"transform", st.error().message});
  }
  return issues;
}

Mat3 SimParams::event_to_rgb() const {
  return transform ? *transform : default_event_to_rgb(event_size, rgb_size, model, 1.0);
}

Result<SimSummary> simulate(const SimParams& params, const std::filesystem::path& out_dir,
                            const Progress& progress) {
  if (const auto issues = params.validate(); !issues.empty()) return Error{issues_text(issues)};
  const auto start = std::chrono::steady_clock::now();
  if (Status s = detail::prepare_output(out_dir); !s) return s.error();
  Run run(params, out_dir, progress);
  auto result = run.execute();
  if (result) {
    result->wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return result;
}

}  // namespace evfuse::sim
