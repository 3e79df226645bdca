#include "application.hpp"

#include <fstream>

#include <nlohmann/json.hpp>

#include "conversion.hpp"
#include "evfuse/dds/publisher.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/msg/ExtrinsicPubSubTypes.h"
#include "evfuse/service/runtime.hpp"
#include "params.hpp"

namespace evfuse::event_frames {

namespace {

using PacketSub = dds::Subscriber<msg::EventPacketPubSubType>;
using ImageSub = dds::Subscriber<msg::ImagePubSubType>;
using CalibSub = dds::Subscriber<msg::ExtrinsicCalibrationPubSubType>;
using ImagePub = dds::Publisher<msg::ImagePubSubType>;

/// @brief Sensor time <-> common clock, from the newest packet header.
struct TimeMap {
  std::int64_t stamp_ns = 0;
  std::int64_t t_us = 0;
  bool valid = false;
  Timestamp to_common(Microseconds t) const {
    return from_wire_ns(static_cast<std::uint64_t>(stamp_ns + (t.count() - t_us) * 1000));
  }
  Microseconds to_sensor(std::uint64_t ns) const {
    return Microseconds(t_us + (static_cast<std::int64_t>(ns) - stamp_ns) / 1000);
  }
};

struct Counters {
  std::uint64_t events = 0, kept = 0, packets = 0, malformed = 0, gaps = 0, frames = 0;
};

class Frames {
 public:
  Frames(const Params& p, service::Runtime& rt, PacketSub packets, ImagePub frames)
      : p_(p),
        rt_(rt),
        packets_(std::move(packets)),
        frames_pub_(std::move(frames)),
        chain_(p.filters),
        accumulator_(p.accumulation) {
    if (p.alignment) aligner_.emplace(*p.alignment);
    // Room for (retention + window) at the sensor's peak rate of 30 Mev/s.
    const auto span = p.accumulation.retention + p.accumulation.window;
    accumulator_.prefault(static_cast<std::size_t>(span.count()) * 30);
    decoded_.reserve(EVFUSE_EVENT_PACKET_CAPACITY);
    filtered_.reserve(EVFUSE_EVENT_PACKET_CAPACITY);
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
    rt_.ready();
    while (!rt_.stop_requested()) {
      rt_.heartbeat();
      if (packets_.wait(std::chrono::milliseconds(50))) take_packets();
      if (rgb_) take_rgb_stamps();
      if (calib_) take_calibration();
    }
    write_report();
    rt_.log().info("received {} events in {} packets ({} kept by the filters), {} frames sent",
                   c_.events, c_.packets, c_.kept, c_.frames);
    return 0;
  }

 private:
  // One packet at a time, copied out and its loan returned before any processing: the loan
  // must not outlive its writer (see dds::drain()).
  void take_packets() {
    for (int n = 0; n < 16; ++n) {
      decoded_.clear();
      Microseconds t_end{};
      std::uint64_t seq = 0;
      bool ok = false;
      {
        auto batch = packets_.take(1);
        if (batch->empty()) break;
        const msg::EventPacket& m = (*batch)[0];
        ok =
            from_msg(m, decoded_) && m.width() == p_.sensor.width && m.height() == p_.sensor.height;
        seq = m.header().seq();
        map_ = {static_cast<std::int64_t>(m.header().stamp_ns()), m.t_begin_us(), true};
        t_end = Microseconds(m.t_end_us());
        if (!batch->still_valid(0)) continue;  // overwritten while copied: counted by the reader
      }
      accept(ok, seq, t_end);
    }
    rt_.health().set_overwritten(packets_.stats().overwritten);
  }

  void accept(bool ok, std::uint64_t seq, Microseconds t_end) {
    if (!ok) {
      ++c_.malformed;
      rt_.health().add_errors();
      return;
    }
    if (have_seq_ && seq != next_seq_) {
      c_.gaps += seq - next_seq_;
      rt_.health().add_drops(seq - next_seq_);
    }
    have_seq_ = true;
    next_seq_ = seq + 1;
    ++c_.packets;
    c_.events += decoded_.size();
    rt_.health().add_processed(decoded_.size());
    process(t_end);
  }

  void process(Microseconds t_end) {
    filtered_.clear();
    c_.kept += chain_.process(decoded_, filtered_);
    ready_.clear();
    accumulator_.push(filtered_, ready_);
    accumulator_.flush(t_end, ready_);
    for (const auto& f : ready_) publish(f);
  }

  void publish(const events::Frame& f) {
    const cv::Mat* image = &f.image;
    if (aligner_) {
      aligner_->warp(f.image, aligned_);
      image = &aligned_;
    }
    auto loan = frames_pub_.loan();
    if (!loan) {
      rt_.health().add_drops();
      return;
    }
    const Timestamp stamp = map_.to_common(f.t);
    to_msg(*image, f.t, stamp, c_.frames, p_.output.sensor_id, p_.accumulation.signed_polarity,
           **loan);
    if (frames_pub_.publish(std::move(*loan))) {
      ++c_.frames;
      rt_.health().record_latency(CommonClock::now() - stamp);
    }
  }

  void take_rgb_stamps() {
    auto batch = rgb_->take(16);
    for (std::size_t i = 0; i < batch->size(); ++i) {
      const std::uint64_t ns = (*batch)[i].header().stamp_ns();
      if (batch->still_valid(i) && map_.valid) accumulator_.request(map_.to_sensor(ns));
    }
  }

  void take_calibration() {
    auto batch = calib_->take(4);
    for (std::size_t i = 0; i < batch->size(); ++i) {
      if (!aligner_) continue;
      auto params = aligner_->params();
      for (int k = 0; k < 9; ++k) params.transform.val[k] = (*batch)[i].transform()[k];
      if (!params.validate().empty()) {
        rt_.log().warn("ignored an extrinsic calibration that is not invertible");
        continue;
      }
      aligner_.emplace(params);
      rt_.log().info("extrinsic calibration updated (error {:.2f} px)",
                     (*batch)[i].reprojection_error_px());
    }
  }

  void write_report() const {
    if (p_.output.report_path.empty()) return;
    nlohmann::json j = {
        {"events_received", c_.events}, {"events_kept", c_.kept},
        {"packets", c_.packets},        {"malformed_packets", c_.malformed},
        {"sequence_gaps", c_.gaps},     {"overwritten", packets_.stats().overwritten},
        {"frames_published", c_.frames}};
    std::ofstream(p_.output.report_path) << j.dump(2) << "\n";
  }

  const Params& p_;
  service::Runtime& rt_;
  PacketSub packets_;
  ImagePub frames_pub_;
  std::optional<ImageSub> rgb_;
  std::optional<CalibSub> calib_;
  events::FilterChain chain_;
  events::Accumulator accumulator_;
  std::optional<events::EventAligner> aligner_;
  std::vector<Event> decoded_, filtered_;
  std::vector<events::Frame> ready_;
  cv::Mat aligned_;
  TimeMap map_;
  Counters c_;
  bool have_seq_ = false;
  std::uint64_t next_seq_ = 0;
};

int start(const Params& p, service::Runtime& rt) {
  auto packets = PacketSub::create(rt.participant(), p.input.events_topic, "events_reader");
  auto frames = ImagePub::create(rt.participant(), p.output.frame_topic, "sensor_writer");
  if (!packets || !frames) {
    rt.log().error("{}", packets ? frames.error().message : packets.error().message);
    return 3;
  }
  Frames app(p, rt, std::move(packets.value()), std::move(frames.value()));
  if (Status s = app.connect_optional_inputs(); !s) {
    rt.log().error("{}", s.error().message);
    return 3;
  }
  return app.run();
}

}  // namespace

int run(const service::ServiceArgs& args, service::StopSignal& stop) {
  return service::run<Params>(args, stop, start);
}

}  // namespace evfuse::event_frames
