#include "application.hpp"

#include <future>
#include <memory>

#include <fmt/format.h>

#include "drift_monitor.hpp"
#include "evfuse/calib/config.hpp"
#include "evfuse/dds/publisher.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/service/runtime.hpp"
#include "evfuse/wire/event_packet.hpp"
#include "evfuse/wire/extrinsic.hpp"
#include "evfuse/wire/image.hpp"
#include "evfuse/wire/sequence.hpp"
#include "evfuse/wire/topics.hpp"
#include "params.hpp"
#include "window.hpp"

namespace evfuse::calibration {

namespace {

using PacketSub = dds::Subscriber<wire::EventPacketTopic>;
using ImageSub = dds::Subscriber<wire::ImageTopic>;
using CalibPub = dds::Publisher<wire::ExtrinsicTopic>;
using SteadyClock = std::chrono::steady_clock;

calib::CalibrationResult calibrate(const calib::CalibrationParams& p, const Job& job) {
  try {
    calib::CalibrationPipeline pipeline(p, job.sensor, job.frames.size());
    pipeline.set_events(job.events);
    for (const auto& f : job.frames) pipeline.add_frame(f.image, f.t);
    return pipeline.finish();
  } catch (const std::exception& e) {
    calib::CalibrationResult r;
    r.status = calib::CalibStatus::kNoFrames;
    r.message = std::string("calibration failed: ") + e.what();
    return r;
  }
}

WindowParams window_params(const Params& p) {
  return {p.schedule.window, p.schedule.max_fps, p.input.rgb_time_offset, 16};
}

class Calibrator {
 public:
  Calibrator(const Params& p, service::Runtime& rt, service::StopSignal& stop, PacketSub packets,
             ImageSub images, CalibPub out)
      : p_(p),
        rt_(rt),
        stop_(stop),
        packets_(std::move(packets)),
        images_(std::move(images)),
        out_(std::move(out)),
        packets_in_(inputs_.attach(packets_)),
        images_in_(inputs_.attach(images_)),
        wake_(rt.watch(inputs_)),
        scorer_({p.algorithm.event_edges, p.algorithm.rgb_edges, p.monitor.tolerance_px,
                 p.monitor.frames}),
        window_(window_params(p)),
        drift_({p.monitor.drift_ratio, p.monitor.confirm}),
        wanted_(p.schedule.mode != Mode::kOnDemand),
        seen_requests_(stop.user_requests()) {
    decoded_.reserve(wire::kEventPacketCapacity);
  }

  int run() {
    rt_.ready();
    rt_.log().info("calibration mode {}, window {:.1f} s", to_string(p_.schedule.mode),
                   seconds(p_.schedule.window));
    while (!rt_.stop_requested()) {
      rt_.heartbeat();
      const dds::Ready ready = rt_.wait(inputs_, std::chrono::milliseconds(100));
      if (ready.has(packets_in_)) take_packets();
      if (ready.has(images_in_)) take_images();
      map_frames();
      schedule();
      collect_calibration();
      monitor();
      update_detail();
    }
    if (job_.valid()) {
      rt_.log().info("waiting for the running calibration to finish");
      job_.wait();
    }
    if (check_.valid()) check_.wait();
    rt_.log().info("{} calibrations published, {} failed or rejected", published_, failed_);
    return service::kExitOk;
  }

 private:
  static double seconds(Nanoseconds d) { return std::chrono::duration<double>(d).count(); }

  void take_packets() {
    for (int n = 0; n < 64; ++n) {
      decoded_.clear();
      std::optional<wire::PacketInfo> info;
      {
        auto batch = packets_.take(1);
        if (batch->empty()) break;
        info = wire::from_msg((*batch)[0], decoded_);
        if (!batch->still_valid(0)) continue;
      }
      accept(info);
    }
    rt_.health().set_overwritten(packets_.stats().overwritten + images_.stats().overwritten);
  }

  void accept(const std::optional<wire::PacketInfo>& info) {
    if (!info) {
      rt_.health().add_errors();
      return;
    }
    track(sequence_.process(info->meta.seq));
    const PacketIntake r = window_.add_packet(to_wire_ns(info->meta.stamp), info->t_begin,
                                              info->t_end, info->geometry, decoded_);
    if (r.restarted) rt_.log().warn("event sensor time went back: the buffers restart");
    rt_.health().add_processed(decoded_.size());
  }

  void track(const wire::SequenceResult& s) {
    rt_.health().add_drops(s.missing);
    if (s.step == wire::SequenceStep::kRestart) {
      rt_.log().warn("event packet sequence restarted (the driver restarted)");
    }
  }

  void take_images() {
    auto batch = images_.take(4);
    for (std::size_t i = 0; i < batch->size(); ++i) {
      cv::Mat img;
      const wire::ImageCheck check = wire::from_msg((*batch)[i], img);
      const wire::ImageMeta meta = wire::meta_of((*batch)[i]);
      if (!batch->still_valid(i)) continue;
      if (check != wire::ImageCheck::kOk) {
        rt_.health().add_errors();
        continue;
      }
      rt_.health().add_drops(window_.add_frame(std::move(img), to_wire_ns(meta.meta.stamp)));
    }
  }

  void map_frames() {
    const std::uint64_t before = window_.frames_mapped();
    window_.map_pending();
    if (before == 0 && window_.frames_mapped() > 0) {
      rt_.log().info("first RGB frame at event sensor time {} us", window_.first_frame_t().count());
    }
  }

  void schedule() {
    const auto now = SteadyClock::now();
    if (p_.schedule.mode == Mode::kPeriodic && !job_.valid() && last_start_ &&
        now - *last_start_ >= p_.schedule.period) {
      wanted_ = true;
    }
    if (const auto n = stop_.user_requests(); n != seen_requests_) {
      seen_requests_ = n;
      rt_.log().info("calibration requested (SIGUSR1)");
      wanted_ = true;
    }
    if (wanted_ && !job_.valid() && window_.full()) start_job();
  }

  void start_job() {
    std::shared_ptr<const Job> job = window_.make_job();
    wanted_ = false;
    last_start_ = SteadyClock::now();
    rt_.log().info(
        "calibrating on {} frames ({:.2f} s) and {} events", job->frames.size(),
        static_cast<double>((job->frames.back().t - job->frames.front().t).count()) / 1e6,
        job->events.size());
    job_info_ = {job->stamp_ns, job->sensor, job->rgb_size};
    job_ = std::async(std::launch::async,
                      [params = p_.algorithm, job] { return calibrate(params, *job); });
  }

  void collect_calibration() {
    if (!job_.valid() || job_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
      return;
    }
    const calib::CalibrationResult r = job_.get();
    if (r.status != calib::CalibStatus::kOk) {
      reject(fmt::format("status {}: {}", calib::to_string(r.status), r.message));
    } else if (r.reprojection_error_px > p_.max_error_px) {
      reject(fmt::format("reprojection error {:.2f} px > acceptance.max_error_px {:.2f}",
                         r.reprojection_error_px, p_.max_error_px));
    } else {
      publish(r);
    }
  }

  void reject(const std::string& why) {
    ++failed_;
    rt_.health().add_errors();
    rt_.log().warn("calibration not published: {}", why);
  }

  wire::Extrinsic extrinsic(const calib::CalibrationResult& r) const {
    wire::Extrinsic e;
    e.meta = {from_wire_ns(job_info_.stamp_ns), published_, p_.output.sensor_id};
    e.transform = geometry::EventToRgb(r.model, r.transform);
    e.reprojection_error_px = r.reprojection_error_px;
    e.quality = r.refined ? wire::CalibrationQuality::kRefined : wire::CalibrationQuality::kCoarse;
    e.inliers = static_cast<std::uint32_t>(r.pairs_used);
    e.event_size = {job_info_.sensor.width, job_info_.sensor.height};
    e.rgb_size = job_info_.rgb;
    return e;
  }

  void publish(const calib::CalibrationResult& r) {
    wire::to_msg(extrinsic(r), sample_);
    if (!out_.write(sample_)) {
      reject("the DDS write failed");
      return;
    }
    ++published_;
    write_result(r);
    transform_ = r.transform;
    error_px_ = r.reprojection_error_px;
    drift_.published();
    rt_.health().set_impaired(false);
    next_check_ = SteadyClock::now();
    rt_.log().info("calibration published: {}, reprojection error {:.2f} px, {} pairs, {:.1f} s",
                   r.refined ? "refined" : "coarse", r.reprojection_error_px, r.pairs_used,
                   r.seconds_edges + r.seconds_chain + r.seconds_photometric);
  }

  // Atomic (calib::write_result_yaml): a reader never sees half a file.
  void write_result(const calib::CalibrationResult& r) {
    const auto& path = p_.output.result_path;
    if (path.empty()) return;
    const cv::Size event(job_info_.sensor.width, job_info_.sensor.height);
    if (Status s = calib::write_result_yaml(path, r, event, job_info_.rgb, "evfuse-calibration");
        !s) {
      rt_.health().add_errors();
      rt_.log().error("{}", s.error().message);
    }
  }

  void monitor() {
    if (check_.valid() && check_.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
      judge(check_.get());
    }
    if (!p_.monitor.enabled || drift_.state() == DriftState::kNone || check_.valid() ||
        SteadyClock::now() < next_check_) {
      return;
    }
    auto data = window_.make_check(2 * static_cast<std::size_t>(p_.monitor.frames) + 2,
                                   p_.algorithm.event_edges.window);
    if (!data) return;
    next_check_ = SteadyClock::now() + p_.monitor.period;
    check_ = std::async(std::launch::async, [this, d = std::move(*data), t = transform_] {
      return scorer_.process(d.frames, d.events, d.sensor, t);
    });
  }

  void judge(const std::optional<calib::AlignmentScore>& s) {
    switch (drift_.process(s)) {
      case DriftVerdict::kBaseline:
        rt_.log().info("alignment baseline {:.3f} ({} frames, {} points)", s->score, s->frames,
                       s->points);
        break;
      case DriftVerdict::kRecovered:
        rt_.log().info("alignment back to {:.3f} (baseline {:.3f})", s->score,
                       drift_.baseline().value_or(0));
        rt_.health().set_impaired(false);
        break;
      case DriftVerdict::kDrift:
        rt_.health().set_impaired(true);
        rt_.log().warn(
            "calibration drift: alignment score {:.3f} < {:.2f} x baseline {:.3f} for {} checks",
            s->score, p_.monitor.drift_ratio, drift_.baseline().value_or(0), drift_.low_checks());
        if (p_.monitor.recalibrate_on_drift) wanted_ = true;
        break;
      default:
        break;
    }
  }

  void update_detail() {
    rt_.health().set_detail(fmt::format(
        "calibration={} score={:.3f} baseline={:.3f} published={} failed={} error_px={:.2f} "
        "frames={} running={} restarts={}",
        to_string(drift_.state()), drift_.score(), drift_.baseline().value_or(0), published_,
        failed_, error_px_, window_.frames(), job_.valid() ? 1 : 0, sequence_.restarts()));
  }

  struct JobInfo {
    std::uint64_t stamp_ns = 0;
    SensorSize sensor{};
    cv::Size rgb;
  };

  const Params& p_;
  service::Runtime& rt_;
  service::StopSignal& stop_;
  PacketSub packets_;
  ImageSub images_;
  CalibPub out_;
  dds::WaitSet inputs_;
  std::size_t packets_in_, images_in_;
  service::StopSignal::Listener wake_;
  calib::AlignmentScorer scorer_;
  CalibrationWindow window_;
  DriftMonitor drift_;
  wire::SequenceTracker sequence_;
  std::vector<Event> decoded_;
  wire::ExtrinsicTopic::type sample_;
  bool wanted_;
  std::uint64_t seen_requests_;
  std::optional<SteadyClock::time_point> last_start_;
  std::future<calib::CalibrationResult> job_;
  JobInfo job_info_;
  std::future<std::optional<calib::AlignmentScore>> check_;
  SteadyClock::time_point next_check_{};
  calib::Mat3 transform_ = calib::Mat3::eye();
  double error_px_ = 0;
  std::uint64_t published_ = 0, failed_ = 0;
};

int start(const Params& p, service::Runtime& rt, service::StopSignal& stop) {
  auto packets = PacketSub::create(rt.participant(), p.input.events_topic, "events_reader");
  auto images = ImageSub::create(rt.participant(), p.input.rgb_topic, "sensor_reader");
  auto out = CalibPub::create(rt.participant(), p.output.topic, "calibration_writer");
  if (!packets || !images || !out) {
    rt.log().error("{}", !packets ? packets.error().message
                                  : (!images ? images.error().message : out.error().message));
    return service::kExitStartup;
  }
  Calibrator app(p, rt, stop, std::move(packets.value()), std::move(images.value()),
                 std::move(out.value()));
  return app.run();
}

}  // namespace

int run(const service::ServiceArgs& args, service::StopSignal& stop) {
  return service::run<Params>(
      args, stop, [&stop](const Params& p, service::Runtime& rt) { return start(p, rt, stop); });
}

}  // namespace evfuse::calibration
