#include "recorder/recorder_core.hpp"

#include "evfuse/core/thread_priority.hpp"

#include <cstdio>
#include <ctime>
#include <utility>

namespace evfuse::recorder {

namespace {

/// @brief Buffers kept for reuse at most (their memory stays allocated between samples); their
/// capacity is bounded too, by a quarter of the queue bound.
constexpr std::size_t kMaxFreeBuffers = 64;

std::string utc_stamp(Timestamp t) {
  const std::time_t s =
      std::chrono::duration_cast<std::chrono::seconds>(t.time_since_epoch()).count();
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
  return buf;
}

std::string short_topic(const std::string& topic) {
  constexpr std::string_view kPrefix = "evfuse/";
  return topic.rfind(kPrefix, 0) == 0 ? topic.substr(kPrefix.size()) : topic;
}

std::uint64_t drops_of(const ChannelStats& c) {
  return c.dropped_queue + c.dropped_source + c.dropped_write;
}

}  // namespace

std::filesystem::path file_name(const OutputParams& p, Timestamp start, std::size_t index) {
  std::string stem = p.path.stem().string();
  if (p.timestamped) stem += "_" + utc_stamp(start);
  if (index > 0) {
    char n[32];
    std::snprintf(n, sizeof n, "_%03zu", index);
    stem += n;
  }
  return p.path.parent_path() / (stem + p.path.extension().string());
}

RecorderCore::RecorderCore(OutputParams params, std::vector<ChannelSpec> channels)
    : p_(std::move(params)), specs_(std::move(channels)) {
  for (const ChannelSpec& c : specs_) stats_.channels.push_back({.topic = c.topic});
}

RecorderCore::~RecorderCore() { (void)stop(); }

Status RecorderCore::start(Timestamp start_time) {
  start_ = start_time;
  std::error_code ec;
  if (const auto dir = p_.path.parent_path(); !dir.empty())
    std::filesystem::create_directories(dir, ec);
  if (ec) return Error{"cannot create " + p_.path.parent_path().string() + ": " + ec.message()};
  if (Status s = open_file(0); !s) return s;
  started_ = true;
  thread_ = std::thread([this] { writer_loop(); });
  return {};
}

std::vector<std::byte> RecorderCore::acquire() {
  std::lock_guard lock(mutex_);
  if (free_.empty()) return {};
  std::vector<std::byte> b = std::move(free_.back());
  free_.pop_back();
  free_bytes_ -= b.capacity();
  b.clear();
  return b;
}

void RecorderCore::recycle(std::vector<std::byte>&& buffer) {
  std::lock_guard lock(mutex_);
  keep_locked(std::move(buffer));
}

void RecorderCore::keep_locked(std::vector<std::byte>&& buffer) {
  if (free_.size() >= kMaxFreeBuffers || free_bytes_ + buffer.capacity() > p_.queue_bytes / 4)
    return;
  free_bytes_ += buffer.capacity();
  free_.push_back(std::move(buffer));
}

bool RecorderCore::push(Sample&& sample) {
  std::unique_lock lock(mutex_);
  ChannelStats& c = stats_.channels.at(sample.channel);
  ++c.received;
  const std::uint64_t size = sample.bytes.size();
  if (!started_ || stopping_ || !stats_.write_error.empty()) {
    ++c.dropped_write;
    ++stats_.dropped;
    return false;
  }
  if (queued_bytes_ + size > p_.queue_bytes && !queue_.empty()) {
    ++c.dropped_queue;
    ++stats_.dropped;
    keep_locked(std::move(sample.bytes));
    return false;
  }
  queued_bytes_ += size;
  stats_.queue_peak_bytes = std::max(stats_.queue_peak_bytes, queued_bytes_);
  queue_.push_back(std::move(sample));
  lock.unlock();
  cv_.notify_one();
  return true;
}

void RecorderCore::add_source_drops(std::size_t channel, std::uint64_t n) {
  if (n == 0) return;
  std::lock_guard lock(mutex_);
  stats_.channels.at(channel).dropped_source += n;
  stats_.dropped += n;
}

void RecorderCore::writer_loop() {
  use_normal_scheduling();  // compression never competes with the real-time receive threads
  std::deque<Sample> batch;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty() && stopping_) return;
      batch.swap(queue_);
    }
    for (Sample& s : batch) {
      const Status st = write_one(s);
      std::uint64_t size = s.bytes.size();
      {
        std::lock_guard lock(mutex_);
        queued_bytes_ -= size;
        ChannelStats& c = stats_.channels.at(s.channel);
        if (st) {
          ++c.written;
          c.bytes += size + s.zero_tail;
          stats_.payload_bytes += size + s.zero_tail;
        } else {
          ++c.dropped_write;
          ++stats_.dropped;
          if (stats_.write_error.empty()) stats_.write_error = st.error().message;
        }
        stats_.file_bytes = closed_files_bytes_ + (writer_ ? writer_->stats().file_bytes : 0);
      }
      recycle(std::move(s.bytes));
    }
    batch.clear();
  }
}

Status RecorderCore::open_file(std::size_t index) {
  // Never overwrite: a restarted recorder (systemd, a second run) takes the next free number.
  while (std::filesystem::exists(file_name(p_, start_, index))) ++index;
  const std::filesystem::path path = file_name(p_, start_, index);
  auto w = io::mcap::Writer::open(path, p_.writer);
  if (!w) return w.error();
  writer_ = std::move(w.value());
  file_index_ = index;
  file_first_log_.reset();
  schema_ids_.clear();
  channel_ids_.assign(specs_.size(), -1);
  std::lock_guard lock(mutex_);
  stats_.files.push_back(path);
  return {};
}

Status RecorderCore::rotate_if_due(const Sample& s) {
  const bool by_size = p_.split_bytes > 0 && writer_->stats().file_bytes >= p_.split_bytes;
  const bool by_time = p_.split_duration.count() > 0 && file_first_log_ &&
                       s.log_time - *file_first_log_ >= p_.split_duration;
  if (!by_size && !by_time) return {};
  if (Status c = writer_->close(); !c) return c;
  closed_files_bytes_ += writer_->stats().file_bytes;
  writer_.reset();
  return open_file(file_index_ + 1);
}

Status RecorderCore::write_one(const Sample& s) {
  if (!writer_) return Error{"no open recording file (an earlier write failed)"};
  if (Status r = rotate_if_due(s); !r) {
    writer_.reset();
    return r;
  }
  if (!file_first_log_) file_first_log_ = s.log_time;
  int& id = channel_ids_.at(s.channel);
  if (id < 0) {
    const ChannelSpec& c = specs_[s.channel];
    auto schema = schema_ids_.find(c.schema_name);
    if (schema == schema_ids_.end()) {
      auto sid = writer_->add_schema(c.schema_name, c.schema_encoding, c.schema_text);
      if (!sid) return sid.error();
      schema = schema_ids_.emplace(c.schema_name, sid.value()).first;
    }
    auto cid = writer_->add_channel(schema->second, c.topic, c.message_encoding, c.metadata);
    if (!cid) return cid.error();
    id = cid.value();
  }
  return writer_->write({.channel_id = static_cast<std::uint16_t>(id),
                         .sequence = s.sequence,
                         .log_time = s.log_time,
                         .publish_time = s.publish_time,
                         .data = s.bytes,
                         .zero_padding = s.zero_tail});
}

Status RecorderCore::stop() {
  if (!started_) return {};
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  started_ = false;
  Status closed;
  if (writer_) {
    closed = writer_->close();
    closed_files_bytes_ += writer_->stats().file_bytes;
    writer_.reset();
  }
  std::lock_guard lock(mutex_);
  stats_.file_bytes = closed_files_bytes_;
  if (!closed && stats_.write_error.empty()) stats_.write_error = closed.error().message;
  if (!stats_.write_error.empty()) return Error{stats_.write_error};
  return {};
}

RecorderStats RecorderCore::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

bool RecorderCore::failed() const {
  std::lock_guard lock(mutex_);
  return !stats_.write_error.empty();
}

std::string RecorderCore::health_detail() const {
  const RecorderStats s = stats();
  char head[160];
  std::snprintf(head, sizeof head, "files=%zu MB=%.1f queue_peak_MB=%.1f dropped=%llu",
                s.files.size(), static_cast<double>(s.file_bytes) / 1e6,
                static_cast<double>(s.queue_peak_bytes) / 1e6,
                static_cast<unsigned long long>(s.dropped));
  std::string out = head;
  for (const ChannelStats& c : s.channels) {
    if (drops_of(c) == 0) continue;
    const std::string item = " " + short_topic(c.topic) + "=" + std::to_string(drops_of(c));
    if (out.size() + item.size() > 255) break;
    out += item;
  }
  return out;
}

}  // namespace evfuse::recorder
