#include <filesystem>
#include <iostream>

#include <opencv2/imgcodecs.hpp>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "evfuse/calib/config.hpp"
#include "evfuse/config/document.hpp"
#include "evfuse/vision/frame_source.hpp"
#include "frame_builder.hpp"
#include "frames_at_stamps.hpp"
#include "params.hpp"
#include "size_option.hpp"

namespace evfuse::cli {

namespace {

namespace fs = std::filesystem;

struct FramesOptions {
  std::string events;
  std::string rgb_timestamps;
  std::string out;
  std::string config;
  std::string calibration;
  std::string rgb_size;
  bool json = false;
  bool quiet = false;
};

fs::path default_event_frames_config() {
  const fs::path installed = fs::path(EVFUSE_INSTALLED_CONFIG_DIR) / "event_frames.yaml";
  if (fs::exists(installed)) return installed;
  return fs::path(EVFUSE_SOURCE_CONFIG_DIR) / "event_frames.yaml";
}

/// Loads the service config and applies --calibration / --rgb-size (alignment on) and
/// frames at RGB stamps only.
Result<event_frames::Params> load_params(const FramesOptions& o) {
  const fs::path file = o.config.empty() ? default_event_frames_config() : fs::path(o.config);
  auto p = config::load<event_frames::Params>(file);
  if (!p) return p.error();
  p->accumulation.period = Microseconds(0);
  if (!o.calibration.empty() || !o.rgb_size.empty()) {
    auto a = p->alignment.value_or(events::EventAligner::Params{});
    a.event_size = p->sensor;
    if (!o.calibration.empty()) {
      auto t = calib::read_transform_yaml(o.calibration);
      if (!t) return Error{"--calibration: " + t.error().message};
      a.transform = *t;
    }
    if (!o.rgb_size.empty() && !parse_size(o.rgb_size, a.rgb_size))
      return Error{"--rgb-size '" + o.rgb_size + "': expected WxH, e.g. 960x600"};
    if (const auto issues = a.validate(); !issues.empty())
      return Error{"alignment." + issues.front().key + ": " + issues.front().message};
    p->alignment = a;
  }
  return p;
}

struct FramesRun {
  std::size_t frames = 0;
  std::uint64_t events = 0;
  std::uint64_t kept = 0;
  std::uint64_t errors = 0;
};

/// Writes each finished frame whose time is an RGB stamp as DIR/<frame name>.png.
class FrameWriter {
 public:
  FrameWriter(const FramesOptions& o, const std::vector<vision::FrameStamp>& stamps)
      : o_(o), total_(stamps.size()) {
    for (const auto& s : stamps) names_.emplace(s.t, s.frame);
  }
  void operator()(const event_frames::BuiltFrame& f) {
    const auto it = names_.find(f.t);
    if (it == names_.end() || !status_) return;
    const fs::path file = fs::path(o_.out) / fs::path(it->second).replace_extension(".png");
    if (!cv::imwrite(file.string(), f.image)) status_ = Error{"cannot write " + file.string()};
    if (++written_ % 100 == 0 && !o_.quiet)
      std::cerr << "frames: " << written_ << " / " << total_ << std::endl;
  }
  const Status& status() const { return status_; }
  std::size_t written() const { return written_; }

 private:
  const FramesOptions& o_;
  std::size_t total_;
  std::map<Microseconds, std::string> names_;
  Status status_;
  std::size_t written_ = 0;
};

/// Every RGB stamp's frame written by FrameWriter (render_at_stamps()).
Result<FramesRun> render(const FramesOptions& o, const event_frames::Params& params,
                         const std::vector<vision::FrameStamp>& stamps) {
  FrameWriter writer(o, stamps);
  std::vector<Microseconds> times;
  for (const auto& s : stamps) times.push_back(s.t);
  auto r =
      render_at_stamps(o.events, params, times, std::ref(writer), [&] { return !writer.status(); });
  if (!r) return r.error();
  if (!writer.status()) return writer.status().error();
  return FramesRun{writer.written(), r->events, r->kept, r->errors};
}

int run(const FramesOptions& o) {
  auto params = load_params(o);
  if (!params) {
    std::cerr << "evfuse frames: " << params.error().message << "\n";
    return 2;
  }
  auto stamps = vision::read_frame_stamps(o.rgb_timestamps);
  if (!stamps) {
    std::cerr << "evfuse frames: " << stamps.error().message << "\n";
    return 2;
  }
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) {
    std::cerr << "evfuse frames: cannot create " << o.out << ": " << ec.message() << "\n";
    return 2;
  }
  auto r = render(o, *params, *stamps);
  if (!r) {
    std::cerr << "evfuse frames: " << r.error().message << "\n";
    return 2;
  }
  if (o.json) {
    std::cout
        << nlohmann::json{{"out", o.out},        {"frames", r->frames}, {"stamps", stamps->size()},
                          {"events", r->events}, {"kept", r->kept},     {"errors", r->errors}}
               .dump()
        << std::endl;
  } else {
    std::cout << "wrote " << r->frames << " of " << stamps->size() << " frames to " << o.out << " ("
              << r->events << " events, " << r->kept << " kept by the filters)\n";
  }
  return r->frames == stamps->size() ? 0 : 1;
}

}  // namespace

}  // namespace evfuse::cli

namespace evfuse::cli {

void add_frames(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "frames",
      "The event_frames service's frames, offline: filters and accumulation of its YAML, one "
      "frame at each RGB stamp (window [t - window, t)), aligned into the RGB image");
  auto o = std::make_shared<FramesOptions>();
  cmd->footer(
      "Output: DIR/<frame>.png per row of --rgb-timestamps (frame,t_us; t on the events' time "
      "base), MONO8 (polarity: 255 ON, 0 OFF, 127 none). Exit 1 when some stamp got no frame.");
  cmd->add_option("--events", o->events, "event recording (RAW EVT 2/2.1/3, DAT, text)")
      ->required();
  cmd->add_option("--rgb-timestamps", o->rgb_timestamps, "CSV frame,t_us (e.g. from simulate)")
      ->required();
  cmd->add_option("--out", o->out, "output folder (created)")->required();
  cmd->add_option("--config", o->config,
                  "event_frames YAML (default: the installed or source deploy/config copy)");
  cmd->add_option("--calibration", o->calibration,
                  "YAML with transform (event px -> RGB px): turns alignment on");
  cmd->add_option("--rgb-size", o->rgb_size, "aligned frame WxH (turns alignment on)");
  cmd->add_flag("--json", o->json, "print a JSON summary");
  cmd->add_flag("--quiet", o->quiet, "no progress on stderr");
  cmd->callback([o, &exit_code] { exit_code = run(*o); });
}

}  // namespace evfuse::cli
