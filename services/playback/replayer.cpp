#include "playback/replayer.hpp"

#include <condition_variable>
#include <cstring>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "evfuse/dds/participant.hpp"
#include "evfuse/dds/publisher.hpp"
#include "evfuse/dds/shm_cleanup.hpp"
#include "evfuse/io/mcap.hpp"
#include "evfuse/wire/cdr.hpp"

namespace evfuse::playback {

namespace {

using SteadyClock = std::chrono::steady_clock;

/// @brief A publisher of one topic, whatever its type.
class Output {
 public:
  virtual ~Output() = default;
  /// @brief Decodes and publishes one payload; false when it failed.
  virtual bool publish(std::span<const std::byte> cdr) = 0;
  virtual int matched() const = 0;
  /// @brief Touches every sample of the writer's pool once, so that the first samples of the
  /// replay are not late by the page faults of a fresh shared-memory pool (~3 ms per image).
  virtual void warm() = 0;
};

template <class PubSubType>
class TypedOutput final : public Output {
 public:
  explicit TypedOutput(dds::Publisher<PubSubType> pub) : pub_(std::move(pub)) {}

  bool publish(std::span<const std::byte> cdr) override {
    if constexpr (std::is_same_v<PubSubType, wire::HealthTopic>) {
      typename PubSubType::type m;
      if (!wire::decode_cdr(cdr, m)) return false;
      return pub_.write(m);
    } else {
      auto loan = pub_.loan();
      if (!loan) return false;
      if (!wire::decode_cdr(cdr, **loan)) return false;  // the loan is discarded
      return pub_.publish(std::move(*loan));
    }
  }

  int matched() const override { return pub_.matched(); }

  void warm() override {
    if constexpr (!std::is_same_v<PubSubType, wire::HealthTopic>) {
      std::vector<typename dds::Publisher<PubSubType>::Loan> loans;
      while (loans.size() < kWarmLoans) {
        auto loan = pub_.loan();
        if (!loan) break;
        std::memset(static_cast<void*>(&**loan), 0, sizeof(typename PubSubType::type));
        loans.push_back(std::move(*loan));
      }
    }  // the loans are discarded
  }

 private:
  static constexpr std::size_t kWarmLoans = 16;
  dds::Publisher<PubSubType> pub_;
};

template <class PubSubType>
Result<std::unique_ptr<Output>> make(const std::shared_ptr<dds::Participant>& p,
                                     const std::string& topic, const wire::MsgTypeInfo& info) {
  auto pub = dds::Publisher<PubSubType>::create(p, topic, std::string(info.writer_profile));
  if (!pub) return pub.error();
  return std::unique_ptr<Output>(new TypedOutput<PubSubType>(std::move(pub.value())));
}

Result<std::unique_ptr<Output>> make_output(const std::shared_ptr<dds::Participant>& p,
                                            const std::string& topic, wire::MsgType type) {
  const wire::MsgTypeInfo& info = wire::msg_type_info(type);
  switch (type) {
    case wire::MsgType::kImage:
      return make<wire::ImageTopic>(p, topic, info);
    case wire::MsgType::kEventPacket:
      return make<wire::EventPacketTopic>(p, topic, info);
    case wire::MsgType::kTriggerPacket:
      return make<wire::TriggerPacketTopic>(p, topic, info);
    case wire::MsgType::kDetectionList:
      return make<wire::DetectionsTopic>(p, topic, info);
    case wire::MsgType::kFusedObjectList:
      return make<wire::FusedObjectsTopic>(p, topic, info);
    case wire::MsgType::kExtrinsic:
      return make<wire::ExtrinsicTopic>(p, topic, info);
    case wire::MsgType::kHealth:
      return make<wire::HealthTopic>(p, topic, info);
  }
  return Error{"unknown message type"};
}

double seconds(Nanoseconds d) { return std::chrono::duration<double>(d).count(); }

/// @brief The replay's outputs, by channel id.
struct Outputs {
  std::map<std::uint16_t, std::unique_ptr<Output>> by_channel;
  std::map<std::uint16_t, std::string> recorded_topic;
};

Result<Outputs> make_outputs(const ReplayOptions& o, const io::mcap::FileInfo& info,
                             const std::shared_ptr<dds::Participant>& participant,
                             ReplayStats& stats) {
  Outputs out;
  for (const auto& [id, ch] : info.channels) {
    const std::string& topic = ch.channel.topic;
    if (!o.topics.empty() && !o.topics.contains(topic)) continue;
    const auto schema = info.schemas.find(ch.channel.schema_id);
    const auto type = schema == info.schemas.end() || ch.channel.message_encoding != "cdr"
                          ? std::nullopt
                          : wire::msg_type_from_name(schema->second.name);
    if (!type) {
      ++stats.skipped_channels;
      continue;
    }
    const auto remapped = o.remap.find(topic);
    const std::string published = remapped == o.remap.end() ? topic : remapped->second;
    auto output = make_output(participant, published, *type);
    if (!output) return Error{topic + ": " + output.error().message};
    out.by_channel[id] = std::move(output.value());
    out.recorded_topic[id] = topic;
    stats.topics[topic] = {topic, published, std::string(wire::msg_type_info(*type).name), 0, 0};
  }
  for (const std::string& t : o.topics) {
    if (!stats.topics.contains(t)) {
      return Error{o.file.string() + ": no replayable channel '" + t + "' in the recording"};
    }
  }
  return out;
}

void wait_for_subscribers(const ReplayOptions& o, const Outputs& outs,
                          const std::function<bool()>& stop) {
  const auto until = SteadyClock::now() + o.wait_for_subscribers;
  while (SteadyClock::now() < until && !stop()) {
    bool all = true;
    for (const auto& [id, out] : outs.by_channel) all = all && out->matched() > 0;
    if (all) {
      // The writers see the readers; the readers may not see the writers yet (discovery is
      // mutual): a best-effort sample sent now could be lost.
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

/// @brief Reads one pass of the recording on its own thread into a bounded queue of copies, so
/// that decompressing and checking a chunk (a few ms for an image) never delays a due message.
class Prefetch {
 public:
  struct Item {
    std::uint16_t channel = 0;
    Timestamp log_time{};
    std::vector<std::byte> data;
  };

  Prefetch(const io::mcap::Reader& reader, const io::mcap::ReadOptions& options,
           const std::set<std::uint16_t>& channels)
      : thread_([this, &reader, options, channels] { run(reader, options, channels); }) {}
  ~Prefetch() {
    {
      std::lock_guard lock(mutex_);
      cancelled_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  Prefetch(const Prefetch&) = delete;
  Prefetch& operator=(const Prefetch&) = delete;

  /// @brief The next message; nullopt at the end of the pass.
  std::optional<Item> next() {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [this] { return !queue_.empty() || done_; });
    if (queue_.empty()) return std::nullopt;
    Item item = std::move(queue_.front());
    queue_.pop_front();
    bytes_ -= item.data.size();
    cv_.notify_all();
    return item;
  }

  /// @brief The read's outcome; valid once next() returned nullopt.
  Result<io::mcap::ReadStats> result() {
    std::lock_guard lock(mutex_);
    return result_;
  }

 private:
  static constexpr std::size_t kMaxBytes = 128u << 20;

  void run(const io::mcap::Reader& reader, const io::mcap::ReadOptions& options,
           const std::set<std::uint16_t>& channels) {
    auto r = reader.read(options, [&](const io::mcap::MessageRecord& m) {
      if (!channels.contains(m.channel->id)) return true;
      Item item{m.channel->id, m.log_time, {m.data.begin(), m.data.end()}};
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [this] { return cancelled_ || bytes_ < kMaxBytes || queue_.empty(); });
      if (cancelled_) return false;
      bytes_ += item.data.size();
      queue_.push_back(std::move(item));
      cv_.notify_all();
      return true;
    });
    std::lock_guard lock(mutex_);
    result_ = std::move(r);
    done_ = true;
    cv_.notify_all();
  }

  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Item> queue_;
  std::size_t bytes_ = 0;
  bool done_ = false, cancelled_ = false;
  Result<io::mcap::ReadStats> result_{io::mcap::ReadStats{}};
  std::thread thread_;  // last: starts once everything above exists
};

}  // namespace

Result<ReplayStats> replay(const ReplayOptions& o, const std::function<bool()>& stop,
                           const ReplayProgress& progress) {
  auto reader = io::mcap::Reader::open(o.file);
  if (!reader) return reader.error();
  const io::mcap::FileInfo& info = reader->info();
  ReplayStats stats;
  if (!info.start) return stats;  // no message at all
  io::mcap::ReadOptions ro;
  ro.topics = o.topics;
  ro.start = *info.start + o.start;
  if (o.duration) ro.end = *ro.start + *o.duration;
  const Timestamp last = ro.end ? std::min(*ro.end, *info.end) : *info.end;
  stats.recorded_s = std::max(0.0, seconds(last - *ro.start));

  dds::clean_stale_shared_memory();
  auto participant =
      dds::Participant::create({o.domain, o.profiles, o.participant_profile, "evfuse-replay"});
  if (!participant) return participant.error();
  auto outs = make_outputs(o, info, participant.value(), stats);
  if (!outs) return outs.error();
  for (const auto& [id, out] : outs->by_channel) out->warm();
  wait_for_subscribers(o, outs.value(), stop);

  const auto wall0 = SteadyClock::now();
  std::uint64_t messages = 0;
  for (;;) {
    SteadyClock::time_point pass0;  // at the first message, once its chunk is decompressed
    std::optional<Timestamp> first;
    std::set<std::uint16_t> channels;
    for (const auto& [id, out] : outs->by_channel) channels.insert(id);
    std::optional<Prefetch> ahead;
    ahead.emplace(*reader, ro, channels);
    while (auto m = ahead->next()) {
      if (stop()) {
        stats.stopped = true;
        break;
      }
      if (!first) {
        first = m->log_time;
        pass0 = SteadyClock::now();
      }
      if (o.rate > 0) {
        const auto due = pass0 + std::chrono::duration_cast<SteadyClock::duration>(
                                     (m->log_time - *first) / o.rate);
        std::this_thread::sleep_until(due);
        stats.max_lateness_ms =
            std::max(stats.max_lateness_ms,
                     std::chrono::duration<double, std::milli>(SteadyClock::now() - due).count());
      }
      TopicReplayStats& t = stats.topics[outs->recorded_topic[m->channel]];
      if (outs->by_channel.at(m->channel)->publish(m->data)) {
        ++t.published;
        ++stats.published;
      } else {
        ++t.failed;
        ++stats.failed;
      }
      if (progress && (++messages % 64) == 0) {
        progress(seconds(m->log_time - *ro.start), stats.recorded_s, messages);
      }
    }
    if (stats.stopped) break;
    auto read = ahead->result();
    if (!read) return read.error();
    stats.corrupt_chunks += read->corrupt_chunks;
    if (stats.stopped) break;
    ++stats.loops;
    if (progress) progress(stats.recorded_s, stats.recorded_s, messages);
    if (!o.loop || stop() || stats.published + stats.failed == 0) break;
  }
  stats.wall_s = seconds(SteadyClock::now() - wall0);
  return stats;
}

}  // namespace evfuse::playback
