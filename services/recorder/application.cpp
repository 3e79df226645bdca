#include "recorder/application.hpp"

#include <array>
#include <cstring>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>

#include "evfuse/core/thread_priority.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/dds/waitset.hpp"
#include "evfuse/service/report.hpp"
#include "evfuse/wire/cdr.hpp"
#include "evfuse/wire/sequence.hpp"

namespace evfuse::recorder {

namespace {

/// @brief More than any reader history holds: one take empties it.
constexpr std::int32_t kTakeAtMost = 64;

Timestamp stamp_of(std::uint64_t ns) {
  return Timestamp(Nanoseconds(static_cast<std::int64_t>(ns)));
}

/// @brief One subscribed topic, whatever its type.
class Input {
 public:
  virtual ~Input() = default;
  virtual std::size_t attach(dds::WaitSet& ws) = 0;
  /// @brief Encodes every waiting sample into the core's queue.
  virtual void take(RecorderCore& core) = 0;
  virtual dds::SubscriberStats stats() const = 0;
};

/// @brief The CDR payload of `m` in `buf`; returns the zero tail.
template <class Msg>
std::size_t encode(const Msg& m, std::vector<std::byte>& buf) {
  if constexpr (std::is_same_v<Msg, wire::HealthMsg>) {
    wire::encode_cdr(m, buf);
    return 0;
  } else {
    const wire::CdrParts parts = wire::cdr_parts(m);
    buf.resize(wire::kCdrHeaderBytes + parts.body.size());
    std::memcpy(buf.data(), wire::cdr_header_le().data(), wire::kCdrHeaderBytes);
    std::memcpy(buf.data() + wire::kCdrHeaderBytes, parts.body.data(), parts.body.size());
    return parts.zero_tail;
  }
}

/// @brief When Fast DDS received the sample (its reception timestamp, on the common clock), so
/// that the time this thread spent on other topics' samples is not in the log time; `taken` when
/// the stamp is missing or not before it.
Timestamp receive_time(const eprosima::fastdds::dds::SampleInfo& info, Timestamp taken) {
  const auto& t = info.reception_timestamp;
  const Timestamp received =
      from_wire_ns(static_cast<std::uint64_t>(t.seconds()) * 1'000'000'000u + t.nanosec());
  return received.time_since_epoch().count() > 0 && received <= taken ? received : taken;
}

template <class PubSubType>
class TypedInput final : public Input {
 public:
  TypedInput(dds::Subscriber<PubSubType> sub, std::size_t channel)
      : sub_(std::move(sub)), channel_(channel) {}

  std::size_t attach(dds::WaitSet& ws) override { return ws.attach(sub_); }

  void take(RecorderCore& core) override {
    auto batch = sub_.take(kTakeAtMost);
    const Timestamp now = CommonClock::now();
    for (std::size_t i = 0; i < batch->size(); ++i) {
      const auto& m = (*batch)[i];
      Sample s{.channel = channel_,
               .log_time = receive_time(batch->info(i), now),
               .publish_time = stamp_of(m.header().stamp_ns()),
               .sequence = static_cast<std::uint32_t>(m.header().seq()),
               .bytes = core.acquire()};
      s.zero_tail = encode(m, s.bytes);
      if (!batch->still_valid(i)) {
        core.add_source_drops(channel_, 1);
        continue;
      }
      track(batch->info(i), m.header().seq(), core);
      core.push(std::move(s));
    }
  }

  dds::SubscriberStats stats() const override { return sub_.stats(); }

 private:
  /// Sequence numbers per writer: a gap is a sample this reader never got.
  void track(const eprosima::fastdds::dds::SampleInfo& info, std::uint64_t seq,
             RecorderCore& core) {
    std::array<std::uint8_t, 16> writer{};
    std::memcpy(writer.data(), info.publication_handle.value, writer.size());
    const wire::SequenceResult r = writers_[writer].process(seq);
    core.add_source_drops(channel_, r.missing);
  }

  dds::Subscriber<PubSubType> sub_;
  std::size_t channel_;
  std::map<std::array<std::uint8_t, 16>, wire::SequenceTracker> writers_;
};

template <class PubSubType>
Result<std::unique_ptr<Input>> make_input(service::Runtime& rt, const wire::TopicSpec& spec,
                                          std::size_t channel) {
  const std::string profile(wire::msg_type_info(spec.type).reader_profile);
  auto sub = dds::Subscriber<PubSubType>::create(rt.participant(), spec.topic, profile);
  if (!sub) return sub.error();
  return std::unique_ptr<Input>(new TypedInput<PubSubType>(std::move(sub.value()), channel));
}

Result<std::unique_ptr<Input>> make_input_of(service::Runtime& rt, const wire::TopicSpec& spec,
                                             std::size_t channel) {
  switch (spec.type) {
    case wire::MsgType::kImage:
      return make_input<wire::ImageTopic>(rt, spec, channel);
    case wire::MsgType::kEventPacket:
      return make_input<wire::EventPacketTopic>(rt, spec, channel);
    case wire::MsgType::kTriggerPacket:
      return make_input<wire::TriggerPacketTopic>(rt, spec, channel);
    case wire::MsgType::kDetectionList:
      return make_input<wire::DetectionsTopic>(rt, spec, channel);
    case wire::MsgType::kFusedObjectList:
      return make_input<wire::FusedObjectsTopic>(rt, spec, channel);
    case wire::MsgType::kExtrinsic:
      return make_input<wire::ExtrinsicTopic>(rt, spec, channel);
    case wire::MsgType::kHealth:
      return make_input<wire::HealthTopic>(rt, spec, channel);
  }
  return Error{"unknown message type"};
}

Result<std::vector<wire::TopicSpec>> topic_specs(const Params& p) {
  std::vector<wire::TopicSpec> specs;
  for (const std::string& t : p.topics.empty() ? wire::default_topics() : p.topics) {
    auto s = wire::parse_topic_spec(t);
    if (!s) return s.error();
    specs.push_back(s.value());
  }
  return specs;
}

ChannelSpec channel_spec(const wire::TopicSpec& t) {
  const wire::MsgTypeInfo& info = wire::msg_type_info(t.type);
  return {.topic = t.topic,
          .schema_name = std::string(info.schema_name),
          .schema_text = wire::schema_idl(t.type),
          .metadata = {{"dds_type", std::string(info.schema_name)},
                       {"dds_reader_profile", std::string(info.reader_profile)},
                       {"dds_writer_profile", std::string(info.writer_profile)}}};
}

nlohmann::json report_of(const RecorderStats& s, double seconds) {
  nlohmann::json channels = nlohmann::json::object();
  for (const ChannelStats& c : s.channels) {
    channels[c.topic] = {{"received", c.received},           {"written", c.written},
                         {"dropped_queue", c.dropped_queue}, {"dropped_source", c.dropped_source},
                         {"dropped_write", c.dropped_write}, {"bytes", c.bytes}};
  }
  nlohmann::json files = nlohmann::json::array();
  for (const auto& f : s.files) files.push_back(f.string());
  return {
      {"files", files},
      {"file_bytes", s.file_bytes},
      {"payload_bytes", s.payload_bytes},
      {"seconds", seconds},
      {"payload_mb_per_s", seconds > 0 ? static_cast<double>(s.payload_bytes) / 1e6 / seconds : 0},
      {"file_mb_per_s", seconds > 0 ? static_cast<double>(s.file_bytes) / 1e6 / seconds : 0},
      {"queue_peak_bytes", s.queue_peak_bytes},
      {"dropped", s.dropped},
      {"write_error", s.write_error},
      {"channels", channels}};
}

/// @brief Health counters from the core's totals (growth since the last call).
class HealthFeed {
 public:
  void update(service::Runtime& rt, const RecorderCore& core) {
    const RecorderStats s = core.stats();
    std::uint64_t written = 0;
    for (const ChannelStats& c : s.channels) written += c.written;
    rt.health().add_processed(written - written_);
    rt.health().add_drops(s.dropped - dropped_);
    written_ = written;
    dropped_ = s.dropped;
    rt.health().set_detail(core.health_detail());
    rt.health().set_impaired(core.failed());
  }

 private:
  std::uint64_t written_ = 0, dropped_ = 0;
};

void print_progress(const RecorderStats& s, double seconds) {
  std::uint64_t written = 0;
  for (const ChannelStats& c : s.channels) written += c.written;
  std::fprintf(
      stderr, "record: %.1f s, %llu messages, %.1f MB in %zu file(s), %.1f MB/s, %llu dropped\n",
      seconds, static_cast<unsigned long long>(written), static_cast<double>(s.file_bytes) / 1e6,
      s.files.size(), seconds > 0 ? static_cast<double>(s.payload_bytes) / 1e6 / seconds : 0.0,
      static_cast<unsigned long long>(s.dropped));
}

}  // namespace

int record(const Params& p, service::Runtime& rt, double progress_s) {
  auto specs = topic_specs(p);
  if (!specs) {
    rt.log().error("{}", specs.error().message);
    return service::kExitConfig;
  }
  std::vector<ChannelSpec> channels;
  for (const auto& t : specs.value()) channels.push_back(channel_spec(t));
  RecorderCore core(p.output, channels);
  std::vector<std::unique_ptr<Input>> inputs;
  {
    // Data-sharing readers get their own listener thread, which stamps reception: real-time too.
    const ScopedRealtime realtime(rt.realtime_priority());
    for (std::size_t i = 0; i < specs->size(); ++i) {
      auto in = make_input_of(rt, (*specs)[i], i);
      if (!in) {
        rt.log().error("{}", in.error().message);
        return service::kExitStartup;
      }
      inputs.push_back(std::move(in.value()));
    }
  }
  if (Status s = core.start(CommonClock::now()); !s) {
    rt.log().error("{}", s.error().message);
    return service::kExitStartup;
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&t0] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  int code = service::kExitOk;
  {
    dds::WaitSet ws;
    std::vector<std::size_t> index;
    for (auto& in : inputs) index.push_back(in->attach(ws));
    const auto wake = rt.watch(ws);
    rt.log().info("recording {} topics to {}", inputs.size(), core.stats().files.front().string());
    rt.ready();
    HealthFeed feed;
    double next_progress = progress_s;
    while (!rt.stop_requested()) {
      rt.heartbeat();
      const dds::Ready ready = rt.wait(ws, std::chrono::milliseconds(100));
      for (std::size_t i = 0; i < inputs.size(); ++i) {
        if (ready.has(index[i])) inputs[i]->take(core);
      }
      feed.update(rt, core);
      if (core.failed()) {
        rt.log().error("recording stopped: {}", core.stats().write_error);
        code = service::kExitOutputFailed;
        break;
      }
      if (progress_s > 0 && elapsed() >= next_progress) {
        print_progress(core.stats(), elapsed());
        next_progress += progress_s;
      }
    }
  }
  const Status closed = core.stop();
  const RecorderStats s = core.stats();
  if (!closed) {
    rt.log().error("{}", closed.error().message);
    code = service::kExitOutputFailed;
  }
  if (Status r = service::write_report(p.report_path, report_of(s, elapsed())); !r) {
    rt.log().error("{}", r.error().message);
  }
  if (progress_s > 0) print_progress(s, elapsed());
  rt.log().info("recorded {:.1f} MB in {} file(s), {} samples dropped",
                static_cast<double>(s.file_bytes) / 1e6, s.files.size(), s.dropped);
  return code;
}

int run(const service::ServiceArgs& args, service::StopSignal& stop) {
  return service::run<Params>(args, stop,
                              [](const Params& p, service::Runtime& rt) { return record(p, rt); });
}

}  // namespace evfuse::recorder
