#include "application.hpp"

#include <algorithm>
#include <deque>
#include <future>
#include <memory>

#include <fmt/format.h>

#include "conversion.hpp"
#include "drift.hpp"
#include "evfuse/calib/config.hpp"
#include "evfuse/dds/publisher.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/service/runtime.hpp"
#include "params.hpp"
#include "time_map.hpp"

namespace evfuse::calibration {

namespace {

using PacketSub = dds::Subscriber<msg::EventPacketPubSubType>;
using ImageSub = dds::Subscriber<msg::ImagePubSubType>;
using CalibPub = dds::Publisher<msg::ExtrinsicCalibrationPubSubType>;
using SteadyClock = std::chrono::steady_clock;

Microseconds to_us(Nanoseconds d) { return std::chrono::duration_cast<Microseconds>(d); }

/// The data of one calibration, owned by its worker.
struct Job {
  std::vector<TimedFrame> frames;
  std::vector<Event> events;
  std::uint64_t stamp_ns = 0;  ///< common-clock stamp of the newest frame
};

enum class State : std::uint8_t { kNone, kOk, kDrift };

const char* to_string(State s) {
  return s == State::kOk ? "ok" : (s == State::kDrift ? "drift" : "none");
}

calib::CalibrationResult calibrate(const calib::CalibrationParams& p, SensorSize sensor,
                                   const Job& job) {
  try {
    calib::CalibrationPipeline pipeline(p, sensor, job.frames.size());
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
        scorer_({p.algorithm.event_edges, p.algorithm.rgb_edges, p.monitor.tolerance_px,
                 p.monitor.frames}),
        wanted_(p.schedule.mode != Mode::kOnDemand),
        seen_requests_(stop.user_requests()) {
    decoded_.reserve(EVFUSE_EVENT_PACKET_CAPACITY);
  }

  int run() {
    rt_.ready();
    rt_.log().info("calibration mode {}, window {:.1f} s", to_string(p_.schedule.mode),
                   seconds(p_.schedule.window));
    while (!rt_.stop_requested()) {
      rt_.heartbeat();
      if (packets_.wait(std::chrono::milliseconds(20))) take_packets();
      take_images();
      map_pending_frames();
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
    return 0;
  }

 private:
  static double seconds(Nanoseconds d) { return std::chrono::duration<double>(d).count(); }

  void take_packets() {
    for (int n = 0; n < 64; ++n) {
      decoded_.clear();
      bool ok = false;
      std::uint64_t seq = 0, stamp = 0;
      Microseconds t_begin{}, t_end{};
      {
        auto batch = packets_.take(1);
        if (batch->empty()) break;
        const msg::EventPacket& m = (*batch)[0];
        ok = from_msg(m, decoded_) && m.width() > 0 && m.height() > 0 && m.width() <= 65535 &&
             m.height() <= 65535;
        sensor_ = {static_cast<std::uint16_t>(m.width()), static_cast<std::uint16_t>(m.height())};
        seq = m.header().seq();
        stamp = m.header().stamp_ns();
        t_begin = Microseconds(m.t_begin_us());
        t_end = Microseconds(m.t_end_us());
        if (!batch->still_valid(0)) continue;
      }
      accept(ok, seq, stamp, t_begin, t_end);
    }
    rt_.health().set_overwritten(packets_.stats().overwritten + images_.stats().overwritten);
  }

  void accept(bool ok, std::uint64_t seq, std::uint64_t stamp, Microseconds t_begin,
              Microseconds t_end) {
    if (!ok) {
      rt_.health().add_errors();
      return;
    }
    if (have_seq_ && seq != next_seq_) rt_.health().add_drops(seq - next_seq_);
    have_seq_ = true;
    next_seq_ = seq + 1;
    if (t_begin + Microseconds(1'000'000) < newest_t_) restart_timeline(stamp);
    map_.add(stamp, t_begin);
    const Microseconds last = events_.empty() ? Microseconds(0) : events_.back().t;
    for (const Event& e : decoded_) {
      if (e.t >= last) events_.push_back(e);  // keeps the buffer sorted
    }
    newest_t_ = std::max(newest_t_, t_end);
    rt_.health().add_processed(decoded_.size());
    trim();
  }

  // RGB frames still waiting for a packet belong to the old timeline unless they are at most
  // a second older than the first packet of the new one.
  void restart_timeline(std::uint64_t stamp_ns) {
    rt_.log().warn("event sensor time went back: the buffers restart");
    map_.reset();
    events_.clear();
    frames_.clear();
    frame_stamps_.clear();
    newest_t_ = Microseconds(0);
    while (!pending_.empty() && pending_.front().second + 1'000'000'000ULL < stamp_ns) {
      pending_.pop_front();
    }
  }

  void take_images() {
    auto batch = images_.take(4);
    for (std::size_t i = 0; i < batch->size(); ++i) {
      cv::Mat img;
      const bool ok = from_msg((*batch)[i], img);
      const std::uint64_t stamp = (*batch)[i].header().stamp_ns();
      if (!batch->still_valid(i)) continue;
      if (!ok) {
        rt_.health().add_errors();
        continue;
      }
      pending_.push_back({std::move(img), stamp});
    }
    while (pending_.size() > 16) {
      pending_.pop_front();
      rt_.health().add_drops();
    }
  }

  // A frame is mapped once a packet newer than it arrived (its time is then interpolated).
  void map_pending_frames() {
    const Microseconds min_gap = to_us(std::chrono::duration_cast<Nanoseconds>(
        std::chrono::duration<double>(0.9 / p_.schedule.max_fps)));
    while (!pending_.empty() && map_.newest_stamp() >= pending_.front().second) {
      auto [img, stamp] = std::move(pending_.front());
      pending_.pop_front();
      const Microseconds t = *map_.to_sensor(stamp) + to_us(p_.input.rgb_time_offset);
      if (!frames_.empty() && t < frames_.back().t + min_gap) continue;  // max_fps
      rgb_size_ = img.size();
      if (frames_seen_++ == 0)
        rt_.log().info("first RGB frame at event sensor time {} us", t.count());
      frames_.push_back({std::move(img), t});
      frame_stamps_.push_back(stamp);
    }
  }

  void trim() {
    const Microseconds keep = newest_t_ - to_us(p_.schedule.window) - Microseconds(1'000'000);
    while (!frames_.empty() && frames_.front().t < keep) {
      frames_.pop_front();
      frame_stamps_.pop_front();
    }
    const Microseconds ev_keep = keep - Microseconds(100'000);
    if (!events_.empty() && events_.front().t < ev_keep - Microseconds(500'000)) {
      const auto it = std::lower_bound(events_.begin(), events_.end(), ev_keep,
                                       [](const Event& e, Microseconds t) { return e.t < t; });
      events_.erase(events_.begin(), it);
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
    if (wanted_ && !job_.valid() && window_full()) start_job();
  }

  bool window_full() const {
    const Microseconds frame = to_us(std::chrono::duration_cast<Nanoseconds>(
        std::chrono::duration<double>(1.0 / p_.schedule.max_fps)));
    return frames_.size() >= 3 &&
           frames_.back().t - frames_.front().t + frame >= to_us(p_.schedule.window);
  }

  void start_job() {
    auto job = std::make_shared<Job>();
    const Microseconds from = frames_.back().t - to_us(p_.schedule.window);
    for (std::size_t i = 0; i < frames_.size(); ++i) {
      if (frames_[i].t >= from) job->frames.push_back(frames_[i]);
    }
    job->stamp_ns = frame_stamps_.back();
    const Microseconds ev_from = job->frames.front().t - Microseconds(100'000);
    const auto it = std::lower_bound(events_.begin(), events_.end(), ev_from,
                                     [](const Event& e, Microseconds t) { return e.t < t; });
    job->events.assign(it, events_.end());
    wanted_ = false;
    last_start_ = SteadyClock::now();
    rt_.log().info(
        "calibrating on {} frames ({:.2f} s) and {} events", job->frames.size(),
        static_cast<double>((job->frames.back().t - job->frames.front().t).count()) / 1e6,
        job->events.size());
    job_info_ = {job->stamp_ns, sensor_, rgb_size_};
    job_ = std::async(std::launch::async, [params = p_.algorithm, sensor = sensor_, job] {
      return calibrate(params, sensor, *job);
    });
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

  void publish(const calib::CalibrationResult& r) {
    msg::SampleHeader h;
    h.stamp_ns(job_info_.stamp_ns);
    h.seq(published_);
    h.sensor_id(p_.output.sensor_id);
    msg::ExtrinsicCalibration m;
    to_msg(r, {job_info_.sensor.width, job_info_.sensor.height}, job_info_.rgb, h, m);
    if (!out_.write(m)) {
      reject("the DDS write failed");
      return;
    }
    ++published_;
    write_result(r);
    transform_ = r.transform;
    error_px_ = r.reprojection_error_px;
    state_ = State::kOk;
    baseline_.reset();  // the next check sets it
    low_checks_ = 0;
    rt_.health().set_impaired(false);
    next_check_ = SteadyClock::now();
    rt_.log().info("calibration published: {}, reprojection error {:.2f} px, {} pairs, {:.1f} s",
                   r.refined ? "refined" : "coarse", r.reprojection_error_px, r.pairs_used,
                   r.seconds_edges + r.seconds_chain + r.seconds_photometric);
  }

  // Written next to the target, then renamed: a reader never sees half a file.
  void write_result(const calib::CalibrationResult& r) {
    const auto& path = p_.output.result_path;
    if (path.empty()) return;
    auto tmp = path;
    tmp += ".tmp";
    const cv::Size event(job_info_.sensor.width, job_info_.sensor.height);
    Status s = calib::write_result_yaml(tmp, r, event, job_info_.rgb, "evfuse-calibration");
    std::error_code ec;
    if (s) std::filesystem::rename(tmp, path, ec);
    if (!s || ec) {
      rt_.health().add_errors();
      rt_.log().error("cannot write {}: {}", path.string(), !s ? s.error().message : ec.message());
    }
  }

  void monitor() {
    if (check_.valid() && check_.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
      judge(check_.get());
    }
    if (!p_.monitor.enabled || state_ == State::kNone || check_.valid() ||
        SteadyClock::now() < next_check_ || frames_.size() < 3) {
      return;
    }
    next_check_ = SteadyClock::now() + p_.monitor.period;
    const std::size_t n = std::min<std::size_t>(frames_.size(), 2 * p_.monitor.frames + 2);
    std::vector<TimedFrame> frames(frames_.end() - static_cast<std::ptrdiff_t>(n), frames_.end());
    const Microseconds from = frames.front().t - p_.algorithm.event_edges.window;
    const auto it = std::lower_bound(events_.begin(), events_.end(), from,
                                     [](const Event& e, Microseconds t) { return e.t < t; });
    std::vector<Event> events(it, events_.end());
    check_ =
        std::async(std::launch::async,
                   [this, frames = std::move(frames), events = std::move(events), t = transform_,
                    sensor = sensor_] { return scorer_.process(frames, events, sensor, t); });
  }

  void judge(const std::optional<AlignmentScore>& s) {
    if (!s || state_ == State::kNone) return;
    score_ = s->score;
    if (!baseline_) {
      baseline_ = s->score;
      rt_.log().info("alignment baseline {:.3f} ({} frames, {} points)", s->score, s->frames,
                     s->points);
      return;
    }
    if (s->score >= p_.monitor.drift_ratio * *baseline_) {
      low_checks_ = 0;
      if (state_ == State::kDrift) {
        rt_.log().info("alignment back to {:.3f} (baseline {:.3f})", s->score, *baseline_);
        state_ = State::kOk;
        rt_.health().set_impaired(false);
      }
      return;
    }
    if (++low_checks_ < p_.monitor.confirm || state_ == State::kDrift) return;
    state_ = State::kDrift;
    rt_.health().set_impaired(true);
    rt_.log().warn(
        "calibration drift: alignment score {:.3f} < {:.2f} x baseline {:.3f} for {} "
        "checks",
        s->score, p_.monitor.drift_ratio, *baseline_, low_checks_);
    if (p_.monitor.recalibrate_on_drift) wanted_ = true;
  }

  void update_detail() {
    rt_.health().set_detail(fmt::format(
        "calibration={} score={:.3f} baseline={:.3f} published={} failed={} error_px={:.2f} "
        "frames={} running={}",
        to_string(state_), score_, baseline_.value_or(0), published_, failed_, error_px_,
        frames_.size(), job_.valid() ? 1 : 0));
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
  AlignmentScorer scorer_;
  TimeMap map_;
  std::vector<Event> decoded_, events_;
  std::deque<std::pair<cv::Mat, std::uint64_t>> pending_;
  std::deque<TimedFrame> frames_;
  std::deque<std::uint64_t> frame_stamps_;
  SensorSize sensor_{};
  cv::Size rgb_size_;
  Microseconds newest_t_{0};
  bool have_seq_ = false;
  std::uint64_t next_seq_ = 0;
  bool wanted_;
  std::uint64_t seen_requests_;
  std::optional<SteadyClock::time_point> last_start_;
  std::future<calib::CalibrationResult> job_;
  JobInfo job_info_;
  std::future<std::optional<AlignmentScore>> check_;
  SteadyClock::time_point next_check_{};
  State state_ = State::kNone;
  calib::Mat3 transform_ = calib::Mat3::eye();
  double error_px_ = 0, score_ = 0;
  std::optional<double> baseline_;
  int low_checks_ = 0;
  std::uint64_t published_ = 0, failed_ = 0, frames_seen_ = 0;
};

int start(const Params& p, service::Runtime& rt, service::StopSignal& stop) {
  auto packets = PacketSub::create(rt.participant(), p.input.events_topic, "events_reader");
  auto images = ImageSub::create(rt.participant(), p.input.rgb_topic, "sensor_reader");
  auto out = CalibPub::create(rt.participant(), p.output.topic, "calibration_writer");
  if (!packets || !images || !out) {
    rt.log().error("{}", !packets ? packets.error().message
                                  : (!images ? images.error().message : out.error().message));
    return 3;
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
