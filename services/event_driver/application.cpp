#include "application.hpp"

#include <thread>

#include <fmt/format.h>

#include "evfuse/core/replay_clock.hpp"
#include "evfuse/dds/publisher.hpp"
#include "evfuse/events/anti_flicker_filter.hpp"
#include "evfuse/events/packetizer.hpp"
#include "evfuse/events/time_guard.hpp"
#include "evfuse/io/event_source.hpp"
#include "evfuse/service/runtime.hpp"
#include "evfuse/wire/event_packet.hpp"
#include "evfuse/wire/topics.hpp"
#include "params.hpp"

namespace evfuse::event_driver {

namespace {

using EventPub = dds::Publisher<wire::EventPacketTopic>;
using TriggerPub = dds::Publisher<wire::TriggerPacketTopic>;

class Driver {
 public:
  Driver(const Params& p, service::Runtime& rt, std::unique_ptr<io::EventSource> source,
         EventPub events, TriggerPub triggers)
      : p_(p),
        rt_(rt),
        source_(std::move(source)),
        events_pub_(std::move(events)),
        triggers_pub_(std::move(triggers)),
        clock_(p.source.speed),
        packetizer_({p.output.packet_duration, p.output.max_events}),
        guard_(p.time_guard) {
    events_pub_.recreate_after(p.output.recreate_writer_after);
    if (p.anti_flicker) {
      auto af = *p.anti_flicker;
      af.sensor = source_->geometry();
      anti_flicker_.emplace(af);
    }
  }

  int run() {
    wait_for_subscribers();
    rt_.ready();
    bool more = true;
    while (more && !rt_.stop_requested()) {
      rt_.heartbeat();
      decoded_.clear();
      triggers_.clear();
      auto r = source_->next(decoded_, triggers_);
      if (!r) {
        rt_.log().error("{}", r.error().message);
        return service::kExitSourceFailed;
      }
      more = r.value();
      report_errors();
      report_detail();
      step();
    }
    if (!rt_.stop_requested()) packetizer_.flush([this](const events::Slice& s) { send(s); });
    rt_.log().info(
        "replay done: {} events in {} packets, {} trigger edges, {} corrupt words, {} "
        "events dropped, {} events with corrupt time dropped, {} clamped",
        published_events_, packet_seq_, trigger_count_, source_->errors(), dropped_total_,
        guard_.dropped(), guard_.stats().clamped);
    return service::kExitOk;
  }

 private:
  void wait_for_subscribers() {
    const auto end = std::chrono::steady_clock::now() + p_.output.wait_for_subscribers;
    while (events_pub_.matched() == 0 && std::chrono::steady_clock::now() < end &&
           !rt_.wait_for_stop(std::chrono::milliseconds(20))) {
    }
    if (events_pub_.matched() > 0) rt_.wait_for_stop(p_.output.match_settle);
    rt_.log().info("replaying {} at speed {} ({} subscriber(s))", source_->describe(),
                   p_.source.speed, events_pub_.matched());
  }

  void report_time_faults() {
    const std::uint64_t n = guard_.dropped();
    if (n > guard_dropped_seen_) {
      rt_.health().add_errors(n - guard_dropped_seen_);
      rt_.log().warn("time guard: {} events with corrupt time dropped so far", n);
      guard_dropped_seen_ = n;
    }
  }

  void drop(const events::Slice& s) {
    dropped_since_last_ += static_cast<std::uint32_t>(s.events.size());
    dropped_total_ += s.events.size();
    rt_.health().add_drops(s.events.size());
  }

  void report_write_faults() {
    const std::uint64_t n = events_pub_.write_faults();
    if (n > write_faults_seen_) {
      rt_.log().warn("{} packet writes aborted by a stalled reader so far (counted as drops)", n);
      write_faults_seen_ = n;
    }
  }

  /// Loans fail when the writer's pool has no free slot; logged at most once a second.
  void report_loan_failure() {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_loan_log_ < std::chrono::seconds(1)) return;
    last_loan_log_ = now;
    rt_.log().warn("writer pool exhausted: {} packet loans failed so far (counted as drops)",
                   events_pub_.loan_failures());
  }

  /// The events writer replaced after `recreate_writer_after` of failed loans (Fast DDS 2.9.1
  /// loses pool slots to aborted writes; see dds::Publisher::recreate_after()).
  void report_recreation() {
    if (const std::uint64_t n = events_pub_.recreate_failures(); n > recreate_failures_seen_) {
      rt_.log().error("events writer pool lost and a new writer could not be created");
      recreate_failures_seen_ = n;
    }
    if (const std::uint64_t n = events_pub_.recreations(); n > recreations_seen_) {
      rt_.log().warn(
          "events writer pool lost for {:.2f} s ({} aborted writes): writer replaced ({} times)",
          std::chrono::duration<double>(p_.output.recreate_writer_after).count(),
          events_pub_.write_faults(), n);
      recreations_seen_ = n;
    }
  }

  void report_detail() {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_detail_ < std::chrono::milliseconds(100)) return;
    last_detail_ = now;
    rt_.health().set_detail(fmt::format(
        "packets={} loan_failures={} write_faults={} writer_recreations={}", packet_seq_,
        events_pub_.loan_failures(), events_pub_.write_faults(), events_pub_.recreations()));
  }

  void report_errors() {
    const std::uint64_t e = source_->errors();
    if (e > errors_seen_) {
      rt_.health().add_errors(e - errors_seen_);
      rt_.log().warn("{} corrupt words skipped so far", e);
      errors_seen_ = e;
    }
  }

  void step() {
    ordered_.clear();
    guard_.process(decoded_, ordered_);
    report_time_faults();
    std::span<const Event> batch = ordered_;
    if (anti_flicker_) {
      filtered_.clear();
      anti_flicker_->process(ordered_, filtered_);
      batch = filtered_;
    }
    if (!clock_.started() && !batch.empty()) {
      if (p_.source.start_at.time_since_epoch().count() > 0) {
        clock_.start_at(p_.source.start_at, CommonClock::now(), std::chrono::steady_clock::now());
      } else {
        clock_.start(batch.front().t, CommonClock::now(), std::chrono::steady_clock::now());
      }
    }
    packetizer_.push(batch, [this](const events::Slice& s) { send(s); });
    send_triggers();
  }

  void send(const events::Slice& s) {
    if (rt_.stop_requested()) return;
    if (const auto due = clock_.due(s.t_end)) {
      const auto wait = *due - std::chrono::steady_clock::now();
      if (wait > wait.zero() && rt_.wait_for_stop(wait)) return;
    }
    auto loan = events_pub_.loan();
    if (!loan) {
      drop(s);
      report_loan_failure();
      report_recreation();
      return;
    }
    const Timestamp now = CommonClock::now();
    wire::to_msg(s, source_->geometry(),
                 {clock_.stamp(s.t_begin, now), packet_seq_, p_.source.sensor_id},
                 dropped_since_last_, **loan);
    if (!events_pub_.publish(std::move(*loan))) {
      drop(s);
      report_write_faults();
      return;
    }
    ++packet_seq_;
    dropped_since_last_ = 0;
    published_events_ += s.events.size();
    rt_.health().add_processed(s.events.size());
    rt_.health().record_latency(now - clock_.stamp(s.t_end, now));
  }

  void send_triggers() {
    std::span<const TriggerEvent> rest = triggers_;
    while (!rest.empty()) {
      const Timestamp now = CommonClock::now();
      const std::size_t n = wire::to_msg(
          rest, {clock_.stamp(rest.front().t, now), trigger_seq_++, p_.source.sensor_id},
          trigger_sample_);
      triggers_pub_.write(trigger_sample_);
      trigger_count_ += n;
      rest = rest.subspan(n);
    }
  }

  const Params& p_;
  service::Runtime& rt_;
  std::unique_ptr<io::EventSource> source_;
  EventPub events_pub_;
  TriggerPub triggers_pub_;
  ReplayClock clock_;
  events::Packetizer packetizer_;
  events::TimeGuard guard_;
  std::optional<events::AntiFlickerFilter> anti_flicker_;
  std::vector<Event> decoded_, ordered_, filtered_;
  std::vector<TriggerEvent> triggers_;
  wire::TriggerPacketTopic::type trigger_sample_;
  std::uint64_t packet_seq_ = 0, trigger_seq_ = 0, trigger_count_ = 0;
  std::uint64_t published_events_ = 0, dropped_total_ = 0, errors_seen_ = 0;
  std::uint64_t guard_dropped_seen_ = 0, write_faults_seen_ = 0;
  std::uint64_t recreations_seen_ = 0, recreate_failures_seen_ = 0;
  std::uint32_t dropped_since_last_ = 0;
  std::chrono::steady_clock::time_point last_loan_log_{}, last_detail_{};
};

int start(const Params& p, service::Runtime& rt) {
  auto source = io::FileEventSource::open(
      {p.source.path, p.source.format, p.source.geometry, p.source.loop, p.source.chunk_bytes});
  if (!source) {
    rt.log().error("{}", source.error().message);
    return service::kExitStartup;
  }
  auto events = EventPub::create(rt.participant(), p.output.events_topic, "events_writer");
  auto triggers = TriggerPub::create(rt.participant(), p.output.triggers_topic, "triggers_writer");
  if (!events || !triggers) {
    rt.log().error("{}", events ? triggers.error().message : events.error().message);
    return service::kExitStartup;
  }
  return Driver(p, rt, std::move(source.value()), std::move(events.value()),
                std::move(triggers.value()))
      .run();
}

}  // namespace

int run(const service::ServiceArgs& args, service::StopSignal& stop) {
  return service::run<Params>(args, stop, start);
}

}  // namespace evfuse::event_driver
