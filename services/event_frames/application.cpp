#include "application.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "evfuse/dds/publisher.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/service/report.hpp"
#include "evfuse/service/runtime.hpp"
#include "evfuse/wire/event_packet.hpp"
#include "evfuse/wire/extrinsic.hpp"
#include "evfuse/wire/image.hpp"
#include "evfuse/wire/sequence.hpp"
#include "evfuse/wire/topics.hpp"
#include "frame_builder.hpp"
#include "params.hpp"

namespace evfuse::event_frames {

namespace {

using PacketSub = dds::Subscriber<wire::EventPacketTopic>;
using ImageSub = dds::Subscriber<wire::ImageTopic>;
using CalibSub = dds::Subscriber<wire::ExtrinsicTopic>;
using ImagePub = dds::Publisher<wire::ImageTopic>;

class Frames {
 public:
  Frames(const Params& p, service::Runtime& rt, PacketSub packets, ImagePub frames)
      : p_(p), rt_(rt), packets_(std::move(packets)), frames_pub_(std::move(frames)), builder_(p) {
    decoded_.reserve(wire::kEventPacketCapacity);
  }

  Status connect_optional_inputs() {
    if (!p_.input.rgb_topic.empty()) {
      auto s = ImageSub::create(rt_.participant(), p_.input.rgb_topic, "sensor_reader");
      if (!s) return s.error();
      rgb_.emplace(std::move(s.value()));
    }
    if (!p_.input.calibration_topic.empty()) {
      auto s =
          CalibSub::create(rt_.participant(), p_.input.calibration_topic, "calibration_reader");
      if (!s) return s.error();
      calib_.emplace(std::move(s.value()));
    }
    return {};
  }

  int run() {
    inputs_.emplace();
    packets_in_ = inputs_->attach(packets_);
    if (rgb_) rgb_in_ = inputs_->attach(*rgb_);
    if (calib_) calib_in_ = inputs_->attach(*calib_);
    const auto wake = rt_.watch(*inputs_);
    rt_.ready();
    while (!rt_.stop_requested()) {
      rt_.heartbeat();
      const dds::Ready ready = rt_.wait(*inputs_, std::chrono::milliseconds(100));
      if (ready.has(packets_in_)) take_packets();
      if (rgb_ && ready.has(rgb_in_)) take_rgb_stamps();
      if (calib_ && ready.has(calib_in_)) take_calibration();
    }
    inputs_.reset();
    write_report();
    const BuilderCounts& c = builder_.counts();
    rt_.log().info("received {} events in {} packets ({} kept by the filters), {} frames sent",
                   c.events, accepted_, c.kept, published_);
    return service::kExitOk;
  }

 private:
  // One packet at a time, copied out and its loan returned before any processing: the loan
  // must not outlive its writer (see dds::drain()).
  void take_packets() {
    for (int n = 0; n < 16; ++n) {
      decoded_.clear();
      std::optional<wire::PacketInfo> info;
      {
        auto batch = packets_.take(1);
        if (batch->empty()) break;
        info = wire::from_msg((*batch)[0], decoded_);
        if (!batch->still_valid(0)) continue;  // overwritten while copied: counted by the reader
      }
      accept(info);
    }
    rt_.health().set_overwritten(packets_.stats().overwritten);
  }

  void accept(const std::optional<wire::PacketInfo>& info) {
    if (!info || info->geometry != p_.sensor) {
      ++malformed_;
      rt_.health().add_errors();
      return;
    }
    const wire::SequenceResult s = sequence_.process(info->meta.seq);
    rt_.health().add_drops(s.missing);
    if (s.step == wire::SequenceStep::kRestart) {
      rt_.log().warn("event packet sequence restarted at {} (the driver restarted)",
                     info->meta.seq);
    }
    ++accepted_;
    rt_.health().add_processed(decoded_.size());
    // Before processing: frames published during this packet already carry the new value.
    if (s.step == wire::SequenceStep::kFirst || s.step == wire::SequenceStep::kRestart ||
        builder_.restarts_at(info->t_begin)) {
      clean_since_ = info->t_begin;
      gap_ = Microseconds(-1);
    } else if (s.step != wire::SequenceStep::kNext) {
      gap_ = info->t_begin - last_t_end_;
      clean_since_ = std::max(clean_since_, info->t_begin);
    }
    last_t_end_ = info->t_end;
    const std::uint64_t restarts = builder_.counts().timeline_restarts;
    builder_.process(info->meta.stamp, info->t_begin, info->t_end, decoded_,
                     [this](const BuiltFrame& f) { publish(f); });
    const bool restarted = builder_.counts().timeline_restarts != restarts;
    if (restarted) {
      rt_.log().warn("event sensor time went back to {} us: filters and frames restarted",
                     info->t_begin.count());
    }
    // The detail is read once per health period: refresh it every 64 packets (64 ms at 1 ms
    // packets), on every frame and at once on a gap or restart.
    if (accepted_ % 64 == 1 || s.step != wire::SequenceStep::kNext || restarted) refresh_detail();
  }

  /// `frame_t_us`/`frame_sum`: the newest frame's sensor time and checksum; `clean_since_us`:
  /// sensor time of the first packet after the latest input gap, `gap_us` that gap's length
  /// (-1: a new stream or timeline). When the gap is longer than the filters' and the window's
  /// memory, later frames equal a fresh builder's run from that packet.
  void refresh_detail() {
    rt_.health().set_detail(
        fmt::format("packets={} gaps={} missing={} restarts={} timeline_restarts={} frames={} "
                    "frame_t_us={} frame_sum={:016x} clean_since_us={} gap_us={}",
                    accepted_, sequence_.gaps(), sequence_.missing(), sequence_.restarts(),
                    builder_.counts().timeline_restarts, published_, last_frame_t_.count(),
                    last_sum_, clean_since_.count(), gap_.count()));
  }

  void publish(const BuiltFrame& f) {
    auto loan = frames_pub_.loan();
    if (!loan) {
      rt_.health().add_drops();
      return;
    }
    wire::to_msg(f.image, {{f.stamp, published_, p_.output.sensor_id}, f.t, 0}, **loan);
    const std::uint64_t sum = wire::checksum_of(**loan);
    if (frames_pub_.publish(std::move(*loan))) {
      ++published_;
      last_frame_t_ = f.t;
      last_sum_ = sum;
      refresh_detail();
      rt_.health().record_latency(CommonClock::now() - f.stamp);
    }
  }

  void take_rgb_stamps() {
    auto batch = rgb_->take(16);
    for (std::size_t i = 0; i < batch->size(); ++i) {
      const Timestamp stamp = wire::meta_of((*batch)[i]).meta.stamp;
      if (batch->still_valid(i)) builder_.request(stamp);
    }
  }

  void take_calibration() {
    auto batch = calib_->take(4);
    for (std::size_t i = 0; i < batch->size(); ++i) {
      const wire::Extrinsic e = wire::from_msg((*batch)[i]);
      if (Status s = builder_.set_transform(e.transform); !s) {
        rt_.log().warn("ignored an extrinsic calibration: {}", s.error().message);
        continue;
      }
      rt_.log().info("extrinsic calibration updated (error {:.2f} px)", e.reprojection_error_px);
    }
  }

  void write_report() {
    const BuilderCounts& c = builder_.counts();
    const nlohmann::json j = {{"events_received", c.events},
                              {"events_kept", c.kept},
                              {"packets", accepted_},
                              {"malformed_packets", malformed_},
                              {"sequence_gaps", sequence_.missing()},
                              {"sequence_restarts", sequence_.restarts()},
                              {"timeline_restarts", c.timeline_restarts},
                              {"overwritten", packets_.stats().overwritten},
                              {"frames_published", published_}};
    if (Status s = service::write_report(p_.output.report_path, j); !s) {
      rt_.health().add_errors();
      rt_.log().error("{}", s.error().message);
    }
  }

  const Params& p_;
  service::Runtime& rt_;
  PacketSub packets_;
  ImagePub frames_pub_;
  std::optional<ImageSub> rgb_;
  std::optional<CalibSub> calib_;
  std::optional<dds::WaitSet> inputs_;
  std::size_t packets_in_ = 0, rgb_in_ = 0, calib_in_ = 0;
  FrameBuilder builder_;
  wire::SequenceTracker sequence_;
  std::vector<Event> decoded_;
  std::uint64_t accepted_ = 0, malformed_ = 0, published_ = 0, last_sum_ = 0;
  Microseconds clean_since_{0}, last_frame_t_{0}, gap_{-1}, last_t_end_{0};
};

int start(const Params& p, service::Runtime& rt) {
  auto packets = PacketSub::create(rt.participant(), p.input.events_topic, "events_reader");
  auto frames = ImagePub::create(rt.participant(), p.output.frame_topic, "sensor_writer");
  if (!packets || !frames) {
    rt.log().error("{}", packets ? frames.error().message : packets.error().message);
    return service::kExitStartup;
  }
  Frames app(p, rt, std::move(packets.value()), std::move(frames.value()));
  if (Status s = app.connect_optional_inputs(); !s) {
    rt.log().error("{}", s.error().message);
    return service::kExitStartup;
  }
  return app.run();
}

}  // namespace

int run(const service::ServiceArgs& args, service::StopSignal& stop) {
  return service::run<Params>(args, stop, start);
}

}  // namespace evfuse::event_frames
