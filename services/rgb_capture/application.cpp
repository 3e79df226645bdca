#include "application.hpp"

#include <algorithm>
#include <fstream>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "camera.hpp"
#include "evfuse/core/clock_offset.hpp"
#include "evfuse/core/frame_id.hpp"
#include "evfuse/core/replay_clock.hpp"
#include "evfuse/dds/publisher.hpp"
#include "evfuse/service/report.hpp"
#include "evfuse/service/runtime.hpp"
#include "evfuse/vision/frame_source.hpp"
#include "evfuse/vision/intrinsics.hpp"
#include "evfuse/wire/image.hpp"
#include "evfuse/wire/topics.hpp"
#include "params.hpp"

namespace evfuse::rgb_capture {

namespace {

using ImagePub = dds::Publisher<wire::ImageTopic>;
using SteadyClock = std::chrono::steady_clock;

/// Converts raw frames into loaned samples (debayer + optional undistortion) and publishes them.
class FrameWriter {
 public:
  FrameWriter(const Params& p, service::Runtime& rt, ImagePub pub,
              std::optional<vision::Undistorter> undistorter)
      : p_(p), rt_(rt), pub_(std::move(pub)), undistorter_(std::move(undistorter)) {}

  bool write(const cv::Mat& raw, vision::PixelFormat format, Timestamp stamp,
             std::uint64_t frame_id) {
    auto loan = pub_.loan();
    if (!loan) {
      rt_.health().add_drops();
      return false;
    }
    const int channels = vision::output_channels(format);
    const cv::Size size = undistorter_ ? undistorter_->output_size() : raw.size();
    cv::Mat target = wire::image_target(**loan, size, channels);
    if (undistorter_) {
      vision::to_bgr(raw, format, scratch_);
      undistorter_->process(scratch_, target);
    } else {
      vision::to_bgr(raw, format, target);
    }
    wire::finish({{stamp, published_, p_.output.sensor_id},
                  Microseconds(0),
                  static_cast<std::uint32_t>(frame_id)},
                 p_.output.checksum, **loan);
    if (!pub_.publish(std::move(*loan))) {
      rt_.health().add_errors();
      return false;
    }
    ++published_;
    rt_.health().add_processed();
    rt_.health().record_latency(CommonClock::now() - stamp);
    return true;
  }

  std::uint64_t published() const { return published_; }
  int subscribers() const { return pub_.matched(); }

 private:
  const Params& p_;
  service::Runtime& rt_;
  ImagePub pub_;
  std::optional<vision::Undistorter> undistorter_;
  cv::Mat scratch_;
  std::uint64_t published_ = 0;
};

/// Counters of the camera path, reported on evfuse/health and in the run report.
struct CameraCounters {
  std::uint64_t frames = 0, incomplete = 0, lost_frames = 0, connects = 0, losses = 0;
  CameraStats stream;  // current connection
  CameraStats past;    // closed connections, summed
  CameraStats total() const {
    return {past.completed + stream.completed, past.failures + stream.failures,
            past.underruns + stream.underruns, past.resent + stream.resent,
            past.missing + stream.missing};
  }
};

/// Aravis camera: connect with back-off, stream, detect loss, reconnect.
class CameraCapture {
 public:
  CameraCapture(const Params& p, service::Runtime& rt, FrameWriter& out)
      : p_(p),
        rt_(rt),
        out_(out),
        ids_(FrameIdUnwrapper::Params{}),
        clock_({p.camera.clock_window}),
        delay_(p.reconnect.initial) {}

  int run() {
    if (!p_.reconnect.wait_at_start) {
      if (Status s = connect(); !s) {
        rt_.log().error("{} (reconnect.on_missing_at_start: error)", s.error().message);
        return service::kExitStartup;
      }
    }
    rt_.ready();
    while (!rt_.stop_requested()) {
      rt_.heartbeat();
      if (camera_) {
        step();
      } else {
        retry();
      }
    }
    disconnect();
    return service::kExitOk;
  }

  nlohmann::json report() const {
    const CameraStats s = c_.total();
    return {{"frames", c_.frames},          {"published", out_.published()},
            {"incomplete", c_.incomplete},  {"lost_frames", c_.lost_frames},
            {"id_wraps", ids_.wraps()},     {"id_restarts", ids_.restarts()},
            {"connects", c_.connects},      {"losses", c_.losses},
            {"underruns", s.underruns},     {"resent_packets", s.resent},
            {"missing_packets", s.missing}, {"clock_offset_ns", clock_.offset().count()}};
  }

 private:
  Status connect() {
    auto cam = AravisCamera::open(p_.camera);
    if (!cam) {
      rt_.health().set_impaired(true);
      publish_detail("waiting");
      return cam.error();
    }
    camera_ = std::move(cam.value());
    ++c_.connects;
    ids_.reset();
    clock_.reset();
    last_frame_ = SteadyClock::now();
    next_trigger_ = last_frame_;
    delay_ = p_.reconnect.initial;
    rt_.health().set_impaired(false);
    rt_.log().info("streaming from {} ({})", camera_->description(), camera_->applied());
    publish_detail("streaming");
    return {};
  }

  void retry() {
    const auto now = SteadyClock::now();
    if (now < next_attempt_) {
      rt_.wait_for_stop(std::min<Nanoseconds>(next_attempt_ - now, std::chrono::milliseconds(100)));
      return;
    }
    if (Status s = connect(); !s) {
      rt_.log().warn("{} (next attempt in {:.1f} s)", s.error().message,
                     std::chrono::duration<double>(delay_).count());
      next_attempt_ = SteadyClock::now() + delay_;
      delay_ = std::min(delay_ * 2, p_.reconnect.max);
    }
  }

  void disconnect() {
    if (!camera_) return;
    c_.past = c_.total();
    c_.stream = {};
    camera_.reset();
  }

  void step() {
    Nanoseconds timeout = p_.camera.frame_timeout;
    if (p_.camera.trigger == TriggerMode::kSoftware) {
      trigger();
      // Wake up for the next trigger, not only when a frame arrives.
      const auto until_next = next_trigger_ - SteadyClock::now();
      timeout = std::clamp<Nanoseconds>(until_next, std::chrono::milliseconds(1), timeout);
    }
    CameraFrame f;
    switch (camera_->grab(timeout, f)) {
      case GrabStatus::kFrame:
        accept(f);
        break;
      case GrabStatus::kIncomplete:
        ++c_.incomplete;
        rt_.health().add_drops();
        break;
      case GrabStatus::kTimeout:
        if (SteadyClock::now() - last_frame_ > p_.camera.lost_after) lose("no frame for too long");
        break;
      case GrabStatus::kLost:
        lose("control channel lost");
        break;
    }
    if (camera_ && (c_.frames % 25 == 0)) {
      c_.stream = camera_->stats();
      publish_detail("streaming");
    }
  }

  void trigger() {
    const auto now = SteadyClock::now();
    if (now < next_trigger_) return;
    if (Status s = camera_->software_trigger(); !s) rt_.log().warn("{}", s.error().message);
    const auto period = std::chrono::duration_cast<SteadyClock::duration>(
        std::chrono::duration<double>(1.0 / p_.camera.frame_rate_hz));
    next_trigger_ = std::max(next_trigger_ + period, now);
  }

  void accept(const CameraFrame& f) {
    last_frame_ = SteadyClock::now();
    ++c_.frames;
    const FrameIdStep id = ids_.next(f.frame_id);
    if (id.lost > 0) {
      c_.lost_frames += id.lost;
      rt_.health().add_drops(id.lost);
    }
    if (id.restarted && c_.frames > 1) rt_.log().info("camera frame counter restarted");
    const Timestamp stamp = clock_.map(f.device_time, f.arrival);
    out_.write(f.raw, f.format, stamp, f.frame_id);
  }

  void lose(const char* why) {
    ++c_.losses;
    rt_.log().warn("{}: {}; reconnecting", camera_->description(), why);
    disconnect();
    rt_.health().set_impaired(true);
    publish_detail("lost");
    delay_ = p_.reconnect.initial;
    next_attempt_ = SteadyClock::now() + delay_;
  }

  void publish_detail(const char* state) {
    const CameraStats s = c_.total();
    std::ostringstream d;
    d << "camera=" << state << " incomplete=" << c_.incomplete << " lost=" << c_.lost_frames
      << " underruns=" << s.underruns << " resent=" << s.resent << " missing=" << s.missing
      << " reconnects=" << (c_.connects > 0 ? c_.connects - 1 : 0) << " wraps=" << ids_.wraps();
    rt_.health().set_detail(d.str());
  }

  const Params& p_;
  service::Runtime& rt_;
  FrameWriter& out_;
  std::unique_ptr<AravisCamera> camera_;
  FrameIdUnwrapper ids_;
  ClockOffsetEstimator clock_;
  CameraCounters c_;
  Nanoseconds delay_;
  SteadyClock::time_point next_attempt_{};
  SteadyClock::time_point last_frame_{};
  SteadyClock::time_point next_trigger_{};
};

/// Video file or image folder, paced by a ReplayClock.
class FileCapture {
 public:
  FileCapture(const Params& p, service::Runtime& rt, FrameWriter& out,
              std::unique_ptr<vision::FrameSource> source)
      : p_(p), rt_(rt), out_(out), source_(std::move(source)), clock_(p.files.speed) {}

  int run() {
    rt_.ready();
    wait_for_subscribers();
    rt_.log().info("replaying {} ({} frames) at speed {}", p_.files.path.string(), source_->size(),
                   p_.files.speed);
    vision::RecordedFrame f;
    while (!rt_.stop_requested()) {
      rt_.heartbeat();
      if (!source_->next(f)) {
        if (!p_.files.loop || !restart()) break;
        continue;
      }
      note_skips();
      if (!pace(f.t)) break;
      const auto format =
          f.image.channels() == 3 ? vision::PixelFormat::kBGR8 : vision::PixelFormat::kMono8;
      out_.write(f.image, format, clock_.stamp(f.t, CommonClock::now()), 0);
    }
    note_skips();
    rt_.log().info("replay ended: {} frames published, {} unreadable skipped", out_.published(),
                   source_->stats().skipped);
    return service::kExitOk;
  }

  nlohmann::json report() const {
    return {{"frames", source_->stats().frames},
            {"published", out_.published()},
            {"skipped", source_->stats().skipped},
            {"loops", loops_}};
  }

 private:
  void wait_for_subscribers() {
    const auto end = SteadyClock::now() + p_.files.wait_for_subscribers;
    while (out_.subscribers() == 0 && SteadyClock::now() < end &&
           !rt_.wait_for_stop(std::chrono::milliseconds(20))) {
    }
  }

  bool restart() {
    if (Status s = source_->rewind(); !s) {
      rt_.log().error("{}", s.error().message);
      return false;
    }
    ++loops_;
    clock_ = ReplayClock(p_.files.speed);
    return true;
  }

  // Sleeps until the frame is due; false on a stop request.
  bool pace(Microseconds t) {
    if (!clock_.started()) {
      if (p_.files.start_at.time_since_epoch().count() > 0 && loops_ == 0) {
        clock_.start_at(p_.files.start_at, CommonClock::now(), SteadyClock::now());
      } else {
        clock_.start(t, CommonClock::now(), SteadyClock::now());
      }
    }
    const auto due = clock_.due(t);
    while (due && SteadyClock::now() < *due) {
      rt_.heartbeat();
      const auto wait =
          std::min<Nanoseconds>(*due - SteadyClock::now(), std::chrono::milliseconds(200));
      if (rt_.wait_for_stop(wait)) return false;
    }
    return true;
  }

  void note_skips() {
    if (source_->stats().skipped == skipped_) return;
    rt_.health().add_errors(source_->stats().skipped - skipped_);
    skipped_ = source_->stats().skipped;
    rt_.log().warn("skipped an unreadable frame: {}", source_->last_skip());
  }

  const Params& p_;
  service::Runtime& rt_;
  FrameWriter& out_;
  std::unique_ptr<vision::FrameSource> source_;
  ReplayClock clock_;
  std::uint64_t skipped_ = 0;
  std::uint64_t loops_ = 0;
};

Result<std::optional<vision::Undistorter>> load_undistorter(const Params& p) {
  if (p.output.undistort.empty()) return std::optional<vision::Undistorter>{};
  auto k = vision::read_intrinsics_yaml(p.output.undistort.string());
  if (!k) return k.error();
  return std::optional<vision::Undistorter>(vision::Undistorter(*k));
}

void write_report(const Params& p, service::Runtime& rt, const nlohmann::json& j) {
  if (Status s = service::write_report(p.output.report_path, j); !s) {
    rt.log().error("{}", s.error().message);
  }
}

int start(const Params& p, service::Runtime& rt) {
  auto pub = ImagePub::create(rt.participant(), p.output.topic, "sensor_writer");
  if (!pub) {
    rt.log().error("{}", pub.error().message);
    return service::kExitStartup;
  }
  auto undistorter = load_undistorter(p);
  if (!undistorter) {
    rt.log().error("{}", undistorter.error().message);
    return service::kExitStartup;
  }
  FrameWriter out(p, rt, std::move(pub.value()), std::move(undistorter.value()));
  if (p.source == "aravis") {
    CameraCapture capture(p, rt, out);
    const int code = capture.run();
    write_report(p, rt, capture.report());
    return code;
  }
  auto source = vision::open_frame_source({p.files.path, p.files.timestamps_csv, p.files.fps});
  if (!source) {
    rt.log().error("{}", source.error().message);
    return service::kExitStartup;
  }
  FileCapture capture(p, rt, out, std::move(source.value()));
  const int code = capture.run();
  write_report(p, rt, capture.report());
  return code;
}

}  // namespace

int run(const service::ServiceArgs& args, service::StopSignal& stop) {
  return service::run<Params>(args, stop, start);
}

}  // namespace evfuse::rgb_capture
