#include <chrono>
#include <cmath>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "evfuse/sim/simulator.hpp"
#include "output.hpp"

namespace evfuse::sim {

namespace {

/// 8-bit grey (gamma-encoded) -> linear intensity.
cv::Mat linear_lut() {
  cv::Mat lut(1, 256, CV_32FC1);
  for (int i = 0; i < 256; ++i) lut.at<float>(0, i) = static_cast<float>(std::pow(i / 255.0, 2.2));
  return lut;
}

io::LabelFile empty_labels(const VideoParams& p, bool event_view, cv::Size video_size) {
  io::LabelFile f;
  f.annotator = "evfuse simulate --from-video";
  f.sensor_id = event_view ? "video_event_view" : "video";
  f.coordinate_frame = event_view ? "event_pixels" : "rgb_pixels";
  f.image_width = event_view ? p.event_size.width : video_size.width;
  f.image_height = event_view ? p.event_size.height : video_size.height;
  f.comment = "no ground-truth objects: converted from the video " + p.video.string() +
              "; only the transform (calibration_gt.yaml) is ground truth";
  return f;
}

Status check_video(const VideoParams& p, cv::VideoCapture& cap, double& fps, cv::Size& size) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p.video, ec))
    return Error{"--from-video " + p.video.string() + ": cannot open the video (no such file)"};
  if (!cap.open(p.video.string()))
    return Error{"--from-video " + p.video.string() + ": cannot open the video"};
  fps = p.fps > 0 ? p.fps : cap.get(cv::CAP_PROP_FPS);
  if (!(fps > 0 && fps <= 1000))
    return Error{"--from-video " + p.video.string() +
                 ": the video does not state its frame rate; give --rgb-fps"};
  size = {static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)),
          static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT))};
  if (size.width <= 0 || size.height <= 0)
    return Error{"--from-video " + p.video.string() + ": no frame size"};
  return {};
}

}  // namespace

config::Issues VideoParams::validate() const {
  config::Issues issues;
  if (video.empty()) issues.push_back({"from-video", "expected a video file"});
  if (!(seconds >= 0 && seconds <= 3600)) issues.push_back({"seconds", "expected 0..3600 s"});
  if (!(fps >= 0 && fps <= 1000)) issues.push_back({"rgb-fps", "expected 0 (the video's) .. 1000"});
  EventGenerator::Params s = sensor;
  s.sensor = {static_cast<std::uint16_t>(std::clamp(event_size.width, 1, 2047)),
              static_cast<std::uint16_t>(std::clamp(event_size.height, 1, 2047))};
  for (auto& i : s.validate()) issues.push_back(i);
  if (event_size.width < 16 || event_size.height < 16 || event_size.width > 2047 ||
      event_size.height > 2047)
    issues.push_back({"event-size", "expected 16..2047 pixels per side (EVT 3.0 addresses)"});
  if (transform) {
    if (Status st = geometry::check_transform(*transform, model, event_size); !st)
      issues.push_back({"transform", st.error().message});
  }
  return issues;
}

Result<SimSummary> video_to_events(const VideoParams& p, const std::filesystem::path& out_dir,
                                   const Progress& progress) {
  if (const auto issues = p.validate(); !issues.empty()) {
    std::string s;
    for (const auto& i : issues) s += (s.empty() ? "" : "; ") + ("--" + i.key + ": " + i.message);
    return Error{s};
  }
  const auto start = std::chrono::steady_clock::now();
  cv::VideoCapture cap;
  double fps = 0;
  cv::Size size;
  if (Status s = check_video(p, cap, fps, size); !s) return s.error();
  if (Status s = detail::prepare_output(out_dir); !s) return s.error();
  const Mat3 t =
      p.transform ? *p.transform : default_event_to_rgb(p.event_size, size, p.model, 0.9);
  EventGenerator::Params sp = p.sensor;
  sp.sensor = {static_cast<std::uint16_t>(p.event_size.width),
               static_cast<std::uint16_t>(p.event_size.height)};
  sp.background_rate_hz = p.noise ? p.background_rate_hz : 0;
  if (!p.noise) sp.hot_pixel_fraction = 0;
  EventGenerator gen(sp, p.seed * 0x2545F4914F6CDD1DULL + 7);
  const double total_frames = cap.get(cv::CAP_PROP_FRAME_COUNT);
  const int max_frames = p.seconds > 0 ? static_cast<int>(std::floor(p.seconds * fps + 1e-9))
                                       : std::numeric_limits<int>::max();
  detail::EventFileWriter writer;
  if (Status s = writer.open(out_dir / "events.raw", sp.sensor,
                             {{"generator", "evfuse simulate --from-video"},
                              {"time_base", "microseconds, same origin as rgb_timestamps.csv"}});
      !s)
    return s.error();
  const cv::Mat lut = linear_lut();
  std::vector<std::pair<std::string, std::int64_t>> stamps;
  std::vector<Event> events, gallery_events;
  cv::Mat frame, grey, lin, warped, gallery_rgb;
  const int gallery_frame = static_cast<int>(
      std::min<double>(max_frames == std::numeric_limits<int>::max() ? total_frames : max_frames,
                       total_frames) /
      2);
  const Microseconds t_last{static_cast<std::int64_t>(std::llround(
      (std::min<double>(max_frames, total_frames > 0 ? total_frames : 1e9) - 1) * 1e6 / fps))};
  EventStatsAccumulator stats(kFirstFrameUs, kFirstFrameUs + t_last);
  Microseconds gallery_t{0};
  io::LabelFile labels_rgb = empty_labels(p, false, size), labels_eb = empty_labels(p, true, size);
  int i = 0;
  for (; i < max_frames && cap.read(frame); ++i) {
    if (frame.size() != size)
      return Error{"--from-video: frame " + std::to_string(i) + " changes size"};
    const Microseconds ti =
        kFirstFrameUs + Microseconds{static_cast<std::int64_t>(std::llround(i * 1e6 / fps))};
    const std::string name = detail::frame_name(i);
    if (!cv::imwrite((out_dir / "rgb" / name).string(), frame, {cv::IMWRITE_PNG_COMPRESSION, 1}))
      return Error{"cannot write " + (out_dir / "rgb" / name).string()};
    stamps.emplace_back(name, ti.count());
    labels_rgb.frames.push_back({i, ti, name, {}, {}, true});
    labels_eb.frames.push_back({i, ti, name, {}, {}, true});
    if (frame.channels() == 1) {
      grey = frame;
    } else {
      cv::cvtColor(frame, grey, frame.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
    }
    cv::LUT(grey, lut, lin);
    cv::warpPerspective(lin, warped, cv::Mat(t), p.event_size,
                        cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT, 0);
    events.clear();
    if (i == 0) {
      gen.reset(warped, ti);
    } else {
      gen.process(warped, ti, events);
    }
    stats.add(events);
    if (p.gallery && i == gallery_frame) {
      gallery_rgb = frame.clone();
      gallery_t = ti;
    }
    if (p.gallery && i == gallery_frame + 1) {
      for (const Event& e : events) {
        if (e.t < gallery_t + Microseconds{5000}) gallery_events.push_back(e);
      }
    }
    if (Status s = writer.write(events); !s) return s.error();
    if (progress && (i % 25 == 0)) {
      std::ostringstream s;
      s << "frame " << i << " / " << static_cast<int>(std::min<double>(max_frames, total_frames));
      progress(total_frames > 0 ? i / std::min<double>(max_frames, total_frames) : 0, s.str());
    }
  }
  if (i < 2) return Error{"--from-video " + p.video.string() + ": fewer than 2 frames decoded"};
  if (Status s = writer.close(); !s) return s.error();
  if (Status s = detail::write_timestamps(out_dir / "rgb_timestamps.csv", stamps); !s)
    return s.error();
  detail::CalibrationInfo info{t, p.model, p.event_size, size, "video " + p.video.string(), {}, {}};
  if (Status s = detail::write_calibration(out_dir / "calibration_gt.yaml", info); !s)
    return s.error();
  if (Status s = io::write_openlabel(out_dir / "labels_rgb.json", labels_rgb); !s) return s.error();
  if (Status s = io::write_openlabel(out_dir / "labels_eb.json", labels_eb); !s) return s.error();
  SimSummary out;
  out.files = {
      "rgb/",          "rgb_timestamps.csv", "events.raw", "calibration_gt.yaml", "labels_rgb.json",
      "labels_eb.json"};
  if (p.gallery && !gallery_rgb.empty()) {
    if (Status s = detail::write_gallery(out_dir / "gallery", "video", gallery_rgb, gallery_events,
                                         p.event_size, t, {});
        !s)
      return s.error();
    out.files.push_back("gallery/");
  }
  out.frames = i;
  out.events = stats.finish();
  out.transform = t;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace evfuse::sim
