#include "playback/replayer.hpp"

#include <algorithm>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <thread>
#include <type_traits>
#include <vector>

#include "evfuse/core/stats.hpp"
#include "evfuse/core/thread_priority.hpp"
#include "evfuse/dds/participant.hpp"
#include "evfuse/dds/publisher.hpp"
#include "evfuse/dds/shm_cleanup.hpp"
#include "evfuse/io/mcap.hpp"
#include "evfuse/wire/cdr.hpp"

namespace evfuse::playback {

namespace {

using SteadyClock = std::chrono::steady_clock;

/// @brief A sample decoded ahead of its due time: sending it costs only the write.
class Prepared {
 public:
  virtual ~Prepared() = default;  ///< an unsent loan goes back to its writer
  /// @brief Publishes the sample; false when the write failed.
  virtual bool send() = 0;
};

/// @brief A publisher of one topic, whatever its type.
class Output {
 public:
  virtual ~Output() = default;
  /// @brief Decodes one payload into a loaned sample (a copy for health); nullptr when it failed.
  virtual std::unique_ptr<Prepared> prepare(std::span<const std::byte> cdr) = 0;
  virtual int matched() const = 0;
  /// @brief Touches every sample of the writer's pool once, so that the first samples of the
  /// replay are not late by the page faults of a fresh shared-memory pool (~3 ms per image).
  virtual void warm() = 0;
};

template <class PubSubType>
class TypedOutput final : public Output {
 public:
  explicit TypedOutput(dds::Publisher<PubSubType> pub) : pub_(std::move(pub)) {}

  std::unique_ptr<Prepared> prepare(std::span<const std::byte> cdr) override {
    auto p = std::make_unique<Sample>(pub_);
    if constexpr (kPlain) {
      p->sample.emplace();
      if (!wire::decode_cdr(cdr, *p->sample)) return nullptr;
    } else {
      auto loan = pub_.loan();
      if (!loan) return nullptr;
      if (!wire::decode_cdr(cdr, **loan)) return nullptr;  // the loan is discarded
      p->sample.emplace(std::move(*loan));
    }
    return p;
  }

  int matched() const override { return pub_.matched(); }

  void warm() override {
    if constexpr (!kPlain) {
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
  /// Health samples hold strings: copied by write(), not loaned.
  static constexpr bool kPlain = std::is_same_v<PubSubType, wire::HealthTopic>;
  static constexpr std::size_t kWarmLoans = 16;

  struct Sample final : Prepared {
    using Held = std::conditional_t<kPlain, typename PubSubType::type,
                                    typename dds::Publisher<PubSubType>::Loan>;
    explicit Sample(dds::Publisher<PubSubType>& p) : pub(p) {}
    bool send() override {
      bool ok = false;
      if constexpr (kPlain) {
        ok = pub.write(*sample);
      } else {
        ok = pub.publish(std::move(*sample));
      }
      sample.reset();
      return ok;
    }
    dds::Publisher<PubSubType>& pub;
    std::optional<Held> sample;
  };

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
    use_normal_scheduling();  // started by the dispatcher, which may run real-time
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

/// @brief One topic's preparation thread: decodes the payloads handed to it, in order, into
/// samples ready to send, so that a slow decode (a 6.9 MB image) happens before its due time and
/// in parallel with the other topics'. The replay's dispatcher sends them at their due times.
class Lane {
 public:
  explicit Lane(Output& output) : output_(output), thread_([this] { run(); }) {}
  ~Lane() {
    {
      std::lock_guard lock(mutex_);
      closing_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  Lane(const Lane&) = delete;
  Lane& operator=(const Lane&) = delete;

  /// @brief True while fewer than kMaxAhead messages are queued or prepared.
  bool can_take() {
    std::lock_guard lock(mutex_);
    return queue_.size() + ready_.size() + (preparing_ ? 1 : 0) < kMaxAhead;
  }

  /// @brief Hands a payload over for preparation (never blocks).
  void push(std::vector<std::byte> data) {
    {
      std::lock_guard lock(mutex_);
      queue_.push_back(std::move(data));
    }
    cv_.notify_all();
  }

  /// @brief Sends the oldest message handed over, waiting for its preparation; false when its
  /// decode, loan or write failed.
  bool send_next() {
    std::unique_ptr<Prepared> p;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [this] { return !ready_.empty(); });
      p = std::move(ready_.front());
      ready_.pop_front();
    }
    return p != nullptr && p->send();
  }

  /// @brief Drops everything handed over and not sent yet (a stop).
  void cancel() {
    std::unique_lock lock(mutex_);
    queue_.clear();
    cv_.wait(lock, [this] { return !preparing_; });
    ready_.clear();
  }

 private:
  static constexpr std::size_t kMaxAhead = 8;

  void run() {
    use_normal_scheduling();
    std::unique_lock lock(mutex_);
    for (;;) {
      cv_.wait(lock, [this] { return closing_ || !queue_.empty(); });
      if (closing_) break;
      std::vector<std::byte> data = std::move(queue_.front());
      queue_.pop_front();
      preparing_ = true;
      lock.unlock();
      std::unique_ptr<Prepared> p = output_.prepare(data);
      lock.lock();
      preparing_ = false;
      ready_.push_back(std::move(p));
      cv_.notify_all();
    }
    ready_.clear();  // unsent loans go back while their writers exist
  }

  Output& output_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::vector<std::byte>> queue_;
  std::deque<std::unique_ptr<Prepared>> ready_;  // nullptr: the preparation failed
  bool preparing_ = false, closing_ = false;
  std::thread thread_;  // last: starts once everything above exists
};

/// @brief Waits for `due` precisely: sleeps (in slices, so that a stop is seen) until `spin`
/// before it, then spins, because a timed sleep wakes up 1.5 ms late at p95 on a small VM (and
/// a yield in the spin gives the core away for as long). False when `stop()` became true.
bool wait_precisely(SteadyClock::time_point due, Nanoseconds spin,
                    const std::function<bool()>& stop) {
  constexpr auto kSlice = std::chrono::milliseconds(100);
  const auto wake = due - std::chrono::duration_cast<SteadyClock::duration>(spin);
  while (SteadyClock::now() < wake) {
    if (stop()) return false;
    std::this_thread::sleep_until(std::min(wake, SteadyClock::now() + kSlice));
  }
  while (SteadyClock::now() < due) {
  }
  return !stop();
}

/// @brief Runs one pass of a replay: hands each message to its topic's lane kLead before it is
/// due and sends the messages in recorded order at their due times.
class Dispatch {
 public:
  Dispatch(const ReplayOptions& o, const std::function<bool()>& stop,
           const ReplayProgress& progress, const Outputs& outs,
           std::map<std::uint16_t, std::unique_ptr<Lane>>& lanes, ReplayStats& stats)
      : o_(o), stop_(stop), progress_(progress), outs_(outs), lanes_(lanes), stats_(stats) {}

  /// @brief Until the end of the pass or a stop (stats.stopped).
  void pass(Prefetch& ahead, Timestamp start) {
    start_ = start;
    first_.reset();
    next_ = ahead.next();
    for (;;) {
      hand_over(ahead);
      if (pending_.empty()) return;
      const Pending& front = pending_.front();
      if (front.due && next_ && lanes_.at(next_->channel)->can_take()) {
        const auto handover = due_of(next_->log_time) - kLead;
        // Wake up to hand the next one over, unless that wake-up (late by a few ms at worst)
        // could make the front late: then the next one is handed over just after it.
        if (handover + o_.spin + kWakeSlack < *front.due) {
          if (!wait_precisely(handover, Nanoseconds{0}, stop_)) return cancel();
          continue;
        }
      }
      if (stop_() || (front.due && !wait_precisely(*front.due, o_.spin, stop_))) return cancel();
      send_front();
    }
  }

  std::uint64_t messages() const { return messages_; }

  /// @brief Lateness quantile q (0..1) over the messages sent on a schedule (the first 2^20 of
  /// them), in ms.
  double lateness_ms(double q) { return quantile(lateness_ms_, q); }

 private:
  /// Handed over this long before it is due: time to decode a large sample, short enough that the
  /// lanes hold little (the read-ahead is bounded by Prefetch).
  static constexpr auto kLead = std::chrono::milliseconds(20);
  /// The first message is due this long after it was read, so that the read-ahead is ahead of the
  /// schedule from the first instant on.
  static constexpr auto kStartLead = std::chrono::milliseconds(200);
  /// How late a timed sleep may wake up here (p99 ~3 ms on a 2-core VM).
  static constexpr auto kWakeSlack = std::chrono::milliseconds(4);
  static constexpr std::size_t kMaxLatenessSamples = 1u << 20;

  struct Pending {
    std::optional<SteadyClock::time_point> due;  // none at rate 0
    std::uint16_t channel;
    Timestamp log_time;
  };

  SteadyClock::time_point due_of(Timestamp log_time) const {
    return pass0_ +
           std::chrono::duration_cast<SteadyClock::duration>((log_time - *first_) / o_.rate);
  }

  void hand_over(Prefetch& ahead) {
    while (next_ && lanes_.at(next_->channel)->can_take()) {
      if (!first_) {
        first_ = next_->log_time;
        pass0_ = SteadyClock::now() + kStartLead;
      }
      std::optional<SteadyClock::time_point> due;
      if (o_.rate > 0) {
        due = due_of(next_->log_time);
        if (!pending_.empty() && *due - kLead > SteadyClock::now()) return;
      }
      pending_.push_back({due, next_->channel, next_->log_time});
      lanes_.at(next_->channel)->push(std::move(next_->data));
      next_ = ahead.next();
    }
  }

  void send_front() {
    const Pending p = pending_.front();
    pending_.pop_front();
    if (p.due) {
      const double late_ms =
          std::chrono::duration<double, std::milli>(SteadyClock::now() - *p.due).count();
      stats_.max_lateness_ms = std::max(stats_.max_lateness_ms, late_ms);
      if (lateness_ms_.size() < kMaxLatenessSamples) lateness_ms_.push_back(late_ms);
    }
    TopicReplayStats& t = stats_.topics[outs_.recorded_topic.at(p.channel)];
    if (lanes_.at(p.channel)->send_next()) {
      ++t.published;
      ++stats_.published;
    } else {
      ++t.failed;
      ++stats_.failed;
    }
    if (progress_ && (++messages_ % 64) == 0) {
      progress_(seconds(p.log_time - start_), stats_.recorded_s, messages_);
    }
  }

  void cancel() {
    stats_.stopped = true;
    for (auto& [id, lane] : lanes_) lane->cancel();
    pending_.clear();
  }

  const ReplayOptions& o_;
  const std::function<bool()>& stop_;
  const ReplayProgress& progress_;
  const Outputs& outs_;
  std::map<std::uint16_t, std::unique_ptr<Lane>>& lanes_;
  ReplayStats& stats_;
  std::deque<Pending> pending_;
  std::optional<Prefetch::Item> next_;
  std::optional<Timestamp> first_;
  SteadyClock::time_point pass0_{};
  Timestamp start_{};
  std::uint64_t messages_ = 0;
  std::vector<double> lateness_ms_;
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

  std::map<std::uint16_t, std::unique_ptr<Lane>> lanes;
  for (const auto& [id, out] : outs->by_channel) lanes[id] = std::make_unique<Lane>(*out);
  Dispatch dispatch{o, stop, progress, *outs, lanes, stats};
  const ScopedRealtime realtime(o.realtime_priority);
  stats.realtime = realtime.active();
  stats.realtime_error = realtime.error();
  const auto wall0 = SteadyClock::now();
  for (;;) {
    std::set<std::uint16_t> channels;
    for (const auto& [id, out] : outs->by_channel) channels.insert(id);
    Prefetch ahead(*reader, ro, channels);
    const std::uint64_t before = stats.published + stats.failed;
    dispatch.pass(ahead, *ro.start);
    if (stats.stopped) break;
    auto read = ahead.result();
    if (!read) return read.error();
    stats.corrupt_chunks += read->corrupt_chunks;
    ++stats.loops;
    if (progress) progress(stats.recorded_s, stats.recorded_s, dispatch.messages());
    if (!o.loop || stop() || stats.published + stats.failed == before) break;
  }
  stats.wall_s = seconds(SteadyClock::now() - wall0);
  stats.lateness_p50_ms = dispatch.lateness_ms(0.50);
  stats.lateness_p95_ms = dispatch.lateness_ms(0.95);
  return stats;
}

}  // namespace evfuse::playback
