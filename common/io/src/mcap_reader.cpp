// MCAP reader. open(): magic and header, then the footer and summary (CRC-checked); without a
// usable summary the data section is scanned record by record, counting messages from the
// message indexes after each chunk (or by decompressing the chunk when they are missing, refer
// to unknown channels or may have been cut off). read(): the data section in file order, one
// chunk in memory at a time; chunk indexes let it skip chunks unread. Every length read from
// the file is checked against the file size before it is used.

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "evfuse/io/mcap.hpp"
#include "mcap_format.hpp"

namespace evfuse::io::mcap {
namespace {

using detail::ByteBuffer;
using detail::Cursor;

constexpr std::size_t kWindow = 16 << 10;                         // read-ahead for small records
constexpr std::uint64_t kMaxChunkBytes = std::uint64_t{1} << 30;  // decompressed chunk cap
constexpr std::uint64_t kMaxZstdRatio = 32768;  // 128 KiB per >= 4-byte zstd block
constexpr std::uint64_t kMaxCompressionName = 64;
constexpr std::uint64_t kChunkFixed = 8 + 8 + 8 + 4;  // times, uncompressed size, crc
constexpr std::uint64_t kMaxSummaryBytes = std::uint64_t{256} << 20;
constexpr std::uint64_t kMaxIndexBytes = std::uint64_t{64} << 20;  // message indexes of a chunk
// The summary CRC also covers the footer's opcode, length and two offsets.
constexpr std::uint64_t kFooterCrcPrefix = 1 + 8 + 8 + 8;

std::string hex(std::uint8_t v) {
  static constexpr char kDigits[] = "0123456789abcdef";
  return std::string("0x") + kDigits[v >> 4] + kDigits[v & 0xF];
}

/// A read-only file read with pread(), with a small read-ahead window.
class File {
 public:
  File() = default;
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  ~File() {
    if (fd_ >= 0) ::close(fd_);
  }

  /// Opens `path`; the error names it.
  Status open(const std::filesystem::path& path) {
    path_ = path.string();
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    struct stat st {};
    if (fd_ < 0 || ::fstat(fd_, &st) != 0) {
      return Error{"mcap: cannot open " + path_ + ": " + std::strerror(errno)};
    }
    if (!S_ISREG(st.st_mode)) return Error{"mcap: " + path_ + " is not a regular file"};
    size_ = static_cast<std::uint64_t>(st.st_size);
    return {};
  }
  std::uint64_t size() const noexcept { return size_; }
  const std::string& path() const noexcept { return path_; }
  /// Set when a read failed for a reason other than the end of the file.
  const std::string& io_error() const noexcept { return io_error_; }

  /// Reads exactly n bytes at `offset` into `out`; false at the end of the file or on error.
  bool read(std::uint64_t offset, std::uint64_t n, ByteBuffer& out) {
    if (offset > size_ || n > size_ - offset) return false;
    out.resize_uninit(static_cast<std::size_t>(n));
    return pread_all(offset, out.data(), static_cast<std::size_t>(n));
  }

  /// A view of n (<= kWindow) bytes at `offset`, valid until the next call; empty when the file
  /// has fewer bytes there.
  std::span<const std::byte> peek(std::uint64_t offset, std::size_t n) {
    if (offset > size_ || n > size_ - offset || n > kWindow) return {};
    if (offset < window_at_ || offset + n > window_at_ + window_.size()) {
      const auto want = static_cast<std::size_t>(std::min<std::uint64_t>(kWindow, size_ - offset));
      window_.resize_uninit(want);
      window_at_ = offset;
      if (!pread_all(offset, window_.data(), want)) {
        window_.clear();
        return {};
      }
    }
    return {window_.data() + (offset - window_at_), n};
  }

 private:
  bool pread_all(std::uint64_t offset, std::byte* dst, std::size_t n) {
    while (n > 0) {
      const ssize_t got = ::pread(fd_, dst, n, static_cast<off_t>(offset));
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) {
        if (got < 0) {
          io_error_ = "mcap: read failed on " + path_ + " at offset " + std::to_string(offset) +
                      ": " + std::strerror(errno);
        }
        return false;
      }
      dst += got;
      n -= static_cast<std::size_t>(got);
      offset += static_cast<std::uint64_t>(got);
    }
    return true;
  }

  int fd_ = -1;
  std::uint64_t size_ = 0;
  std::string path_;
  std::string io_error_;
  ByteBuffer window_;
  std::uint64_t window_at_ = 0;
};

/// A record's opcode and where it is: body at pos + 9, `length` bytes.
struct RecordHead {
  std::uint8_t op = 0;
  std::uint64_t pos = 0;
  std::uint64_t length = 0;
  std::uint64_t body() const noexcept { return pos + detail::kRecordPrefix; }
  std::uint64_t end() const noexcept { return body() + length; }
};

/// The record at `pos` if it lies wholly before `limit`.
bool record_at(File& file, std::uint64_t pos, std::uint64_t limit, RecordHead& out) {
  if (pos > limit || limit - pos < detail::kRecordPrefix) return false;
  const auto b = file.peek(pos, detail::kRecordPrefix);
  if (b.empty()) return false;
  Cursor c(b);
  out.op = c.u8();
  out.length = c.u64();
  out.pos = pos;
  return out.length <= limit - pos - detail::kRecordPrefix;
}

std::optional<Schema> parse_schema(Cursor c) {
  Schema s;
  s.id = c.u16();
  s.name = c.str();
  s.encoding = c.str();
  s.data = c.str();
  if (!c.ok() || s.id == 0) return std::nullopt;
  return s;
}

std::optional<Channel> parse_channel(Cursor c) {
  Channel ch;
  ch.id = c.u16();
  ch.schema_id = c.u16();
  ch.topic = c.str();
  ch.message_encoding = c.str();
  Cursor map = c.sub32();
  while (map.ok() && map.left() > 0) {
    std::string key = map.str();
    std::string value = map.str();
    if (map.ok()) ch.metadata.insert_or_assign(std::move(key), std::move(value));
  }
  if (!c.ok() || !map.ok()) return std::nullopt;
  return ch;
}

/// The fixed fields of a Message record (the data follows).
struct MessageHead {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
};

MessageHead parse_message_head(Cursor& c) {
  MessageHead m;
  m.channel_id = c.u16();
  m.sequence = c.u32();
  m.log_time = c.u64();
  m.publish_time = c.u64();
  return m;
}

/// A Chunk record's fields before its records; `records_at` is their file offset.
struct ChunkHead {
  std::uint64_t start_time = 0;
  std::uint64_t end_time = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint32_t crc = 0;
  std::string compression;
  std::uint64_t records_at = 0;
  std::uint64_t records_size = 0;
};

/// Reads a chunk's head; nullopt when it is malformed.
std::optional<ChunkHead> read_chunk_head(File& file, const RecordHead& r) {
  if (r.length < kChunkFixed + 4 + 8) return std::nullopt;
  const auto fixed = file.peek(r.body(), kChunkFixed + 4);
  Cursor c(fixed);
  ChunkHead h;
  h.start_time = c.u64();
  h.end_time = c.u64();
  h.uncompressed_size = c.u64();
  h.crc = c.u32();
  const std::uint64_t name_size = c.u32();
  if (!c.ok() || name_size > kMaxCompressionName || r.length < kChunkFixed + 4 + name_size + 8) {
    return std::nullopt;
  }
  const std::uint64_t name_at = r.body() + kChunkFixed + 4;
  const auto rest = file.peek(name_at, static_cast<std::size_t>(name_size + 8));
  Cursor n(rest);
  const auto name = n.take(name_size);
  h.compression.assign(reinterpret_cast<const char*>(name.data()), name.size());
  h.records_size = n.u64();
  h.records_at = name_at + name_size + 8;
  if (!n.ok() || h.records_size != r.end() - h.records_at) return std::nullopt;
  return h;
}

/// Decompresses and checks chunk records; buffers are reused between chunks.
class ChunkLoader {
 public:
  ChunkLoader() = default;
  ChunkLoader(const ChunkLoader&) = delete;
  ChunkLoader& operator=(const ChunkLoader&) = delete;
  ~ChunkLoader() {
    if (dctx_ != nullptr) ZSTD_freeDCtx(dctx_);
  }

  /// The chunk's uncompressed records, or nullopt when it cannot be read, decompressed or its
  /// CRC does not match (`io_failed` tells a read error apart).
  std::optional<std::span<const std::byte>> load(File& file, const ChunkHead& h, bool& io_failed) {
    io_failed = false;
    if (h.compression != "" && h.compression != "zstd") return std::nullopt;
    if (h.uncompressed_size > kMaxChunkBytes) return std::nullopt;
    if (h.compression.empty() && h.records_size != h.uncompressed_size) return std::nullopt;
    if (!file.read(h.records_at, h.records_size, raw_)) {
      io_failed = !file.io_error().empty();
      return std::nullopt;
    }
    std::span<const std::byte> records = raw_.view();
    if (h.compression == "zstd") {
      if (!unzstd(h.uncompressed_size)) return std::nullopt;
      records = out_.view();
    }
    if (h.crc != 0 && detail::crc32(records.data(), records.size()) != h.crc) return std::nullopt;
    return records;
  }

 private:
  bool unzstd(std::uint64_t size) {
    out_.clear();
    if (size == 0) return true;
    if (size > raw_.size() * kMaxZstdRatio) return false;
    // One frame (as Writer makes): its header must announce the chunk's size when it says one.
    const unsigned long long framed = ZSTD_getFrameContentSize(raw_.data(), raw_.size());
    if (framed == ZSTD_CONTENTSIZE_ERROR) return false;
    const bool one_frame = ZSTD_findFrameCompressedSize(raw_.data(), raw_.size()) == raw_.size();
    if (framed != ZSTD_CONTENTSIZE_UNKNOWN && (framed > size || (one_frame && framed != size))) {
      return false;
    }
    if (dctx_ == nullptr) dctx_ = ZSTD_createDCtx();
    if (dctx_ == nullptr) return false;
    out_.resize_uninit(static_cast<std::size_t>(size));
    const std::size_t n =
        ZSTD_decompressDCtx(dctx_, out_.data(), out_.size(), raw_.data(), raw_.size());
    return !ZSTD_isError(n) && n == size;
  }

  ZSTD_DCtx* dctx_ = nullptr;
  ByteBuffer raw_;
  ByteBuffer out_;
};

/// Calls visit(op, body cursor) for every whole record in chunk records; false when a record
/// runs past the end (the records are malformed).
template <class Visit>
bool for_each_record(std::span<const std::byte> records, Visit&& visit) {
  Cursor c(records);
  while (c.left() > 0) {
    const std::uint8_t op = c.u8();
    const std::uint64_t length = c.u64();
    const auto body = c.take(length);
    if (!c.ok()) return false;
    if (!visit(op, Cursor(body))) return true;
  }
  return true;
}

/// Message count and log time range of one channel.
struct Tally {
  std::uint64_t count = 0;
  std::uint64_t first = 0;
  std::uint64_t last = 0;
  void add(std::uint64_t t) noexcept {
    first = count == 0 ? t : std::min(first, t);
    last = count == 0 ? t : std::max(last, t);
    ++count;
  }
  void merge(const Tally& o) noexcept {
    if (o.count == 0) return;
    first = count == 0 ? o.first : std::min(first, o.first);
    last = count == 0 ? o.last : std::max(last, o.last);
    count += o.count;
  }
};

/// Parses a MessageIndex body into per-channel tallies; false when malformed.
bool tally_message_index(Cursor c, std::uint16_t& channel, Tally& tally) {
  channel = c.u16();
  Cursor entries = c.sub32();
  if (!c.ok() || entries.left() % 16 != 0) return false;
  while (entries.left() > 0) {
    tally.add(entries.u64());
    (void)entries.u64();
  }
  return true;
}

void add_schema(FileInfo& info, std::optional<Schema> s) {
  if (s) info.schemas.try_emplace(s->id, std::move(*s));
}
void add_channel(FileInfo& info, std::optional<Channel> c) {
  if (c) info.channels.try_emplace(c->id, ChannelInfo{std::move(*c), 0, {}, {}});
}

/// Adds message tallies to the per-channel and file counts (not to info.messages when
/// `count_messages` is false: the statistics record already gave it).
void apply_tallies(FileInfo& info, const std::map<std::uint16_t, Tally>& tallies,
                   bool count_messages) {
  for (const auto& [id, t] : tallies) {
    auto it = info.channels.find(id);
    if (it == info.channels.end() || t.count == 0) continue;
    ChannelInfo& ci = it->second;
    if (count_messages) {
      ci.messages += t.count;
      info.messages += t.count;
    }
    const Timestamp first = from_wire_ns(t.first);
    const Timestamp last = from_wire_ns(t.last);
    ci.first_log_time = ci.first_log_time ? std::min(*ci.first_log_time, first) : first;
    ci.last_log_time = ci.last_log_time ? std::max(*ci.last_log_time, last) : last;
    if (count_messages) {
      info.start = info.start ? std::min(*info.start, first) : first;
      info.end = info.end ? std::max(*info.end, last) : last;
    }
  }
}

/// Scans the data section of a file without a usable summary.
class Scanner {
 public:
  Scanner(File& file, FileInfo& info) : file_(file), info_(info) {}

  /// Scans [begin, limit); returns where read() must stop. `complete` = the file has a footer.
  Result<std::uint64_t> run(std::uint64_t begin, std::uint64_t limit, bool complete) {
    std::uint64_t pos = begin;
    RecordHead r;
    std::optional<std::uint64_t> data_end;
    bool footer = false;
    while (!footer && record_at(file_, pos, limit, r)) {
      if (r.op != detail::kOpMessageIndex) commit(false);
      footer = r.op == detail::kOpFooter;
      if (r.op == detail::kOpDataEnd && !data_end) data_end = r.pos;
      // After the data end only the summary's schema and channel copies are of interest.
      if (!footer && (!data_end || r.op == detail::kOpSchema || r.op == detail::kOpChannel)) {
        visit(r);
      }
      pos = r.end();
    }
    if (!file_.io_error().empty()) return Error{file_.io_error()};
    info_.skipped_bytes = limit - pos;
    // Message indexes cut off mid-write may be incomplete: count such a chunk's messages.
    commit(!complete && !data_end && !footer);
    apply_tallies(info_, tallies_, true);
    return data_end.value_or(pos);
  }

 private:
  void visit(const RecordHead& r) {
    switch (r.op) {
      case detail::kOpSchema:
      case detail::kOpChannel:
      case detail::kOpMessage:
        small_record(r);
        break;
      case detail::kOpChunk:
        chunk_ = read_chunk_head(file_, r);
        pending_.clear();
        index_ok_ = true;
        if (chunk_) {
          ++info_.chunks;
          info_.compressions.insert(chunk_->compression);
          info_.compressed_bytes += chunk_->records_size;
          info_.uncompressed_bytes += chunk_->uncompressed_size;
        }
        break;
      case detail::kOpMessageIndex:
        message_index(r);
        break;
      default:
        break;  // unknown or summary-only records
    }
  }

  void small_record(const RecordHead& r) {
    if (r.op == detail::kOpMessage) {
      const auto b = file_.peek(r.body(), detail::kMessageFixed);
      if (b.empty()) return;
      Cursor c(b);
      const MessageHead m = parse_message_head(c);
      if (info_.channels.count(m.channel_id) != 0) tallies_[m.channel_id].add(m.log_time);
      return;
    }
    if (!file_.read(r.body(), r.length, body_)) return;
    if (r.op == detail::kOpSchema) add_schema(info_, parse_schema(Cursor(body_.view())));
    if (r.op == detail::kOpChannel) add_channel(info_, parse_channel(Cursor(body_.view())));
  }

  void message_index(const RecordHead& r) {
    if (!chunk_) return;
    std::uint16_t channel = 0;
    Tally t;
    if (!file_.read(r.body(), r.length, body_) ||
        !tally_message_index(Cursor(body_.view()), channel, t) ||
        info_.channels.count(channel) == 0 || pending_.count(channel) != 0) {
      index_ok_ = false;
      return;
    }
    pending_[channel] = t;
  }

  /// Counts the last chunk's messages: from its message indexes when they are trusted, else by
  /// decompressing it.
  void commit(bool distrust_index) {
    if (!chunk_) return;
    if (index_ok_ && !pending_.empty() && !distrust_index) {
      for (const auto& [id, t] : pending_) tallies_[id].merge(t);
    } else {
      count_chunk(*chunk_);
    }
    chunk_.reset();
    pending_.clear();
  }

  void count_chunk(const ChunkHead& h) {
    bool io_failed = false;
    const auto records = loader_.load(file_, h, io_failed);
    if (!records) return;
    for_each_record(*records, [&](std::uint8_t op, Cursor c) {
      if (op == detail::kOpSchema) add_schema(info_, parse_schema(c));
      if (op == detail::kOpChannel) add_channel(info_, parse_channel(c));
      if (op == detail::kOpMessage) {
        const MessageHead m = parse_message_head(c);
        if (c.ok() && info_.channels.count(m.channel_id) != 0) {
          tallies_[m.channel_id].add(m.log_time);
        }
      }
      return true;
    });
  }

  File& file_;
  FileInfo& info_;
  ChunkLoader loader_;
  ByteBuffer body_;
  std::optional<ChunkHead> chunk_;          // the chunk whose message indexes may follow
  std::map<std::uint16_t, Tally> pending_;  // its message indexes so far
  bool index_ok_ = true;
  std::map<std::uint16_t, Tally> tallies_;
};

/// The footer's fields.
struct Footer {
  std::uint64_t pos = 0;
  std::uint64_t summary_start = 0;
  std::uint64_t summary_offset_start = 0;
  std::uint32_t crc = 0;
};

/// The footer and closing magic, when the file ends with them.
std::optional<Footer> read_footer(File& file, std::uint64_t header_end) {
  const std::uint64_t tail = detail::kFooterRecord + detail::kMagic.size();
  if (file.size() < header_end + tail) return std::nullopt;
  const auto b = file.peek(file.size() - tail, static_cast<std::size_t>(tail));
  if (b.empty() || std::memcmp(b.data() + detail::kFooterRecord, detail::kMagic.data(), 8) != 0) {
    return std::nullopt;
  }
  Cursor c(b);
  Footer f;
  f.pos = file.size() - tail;
  if (c.u8() != detail::kOpFooter || c.u64() != detail::kFooterBody) return std::nullopt;
  f.summary_start = c.u64();
  f.summary_offset_start = c.u64();
  f.crc = c.u32();
  return f;
}

struct ChunkIndexRecord {
  std::uint64_t start_time = 0;
  std::uint64_t end_time = 0;
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  std::vector<std::pair<std::uint16_t, std::uint64_t>> index_offsets;
  std::uint64_t index_length = 0;
  std::string compression;
  std::uint64_t compressed = 0;
  std::uint64_t uncompressed = 0;
};

std::optional<ChunkIndexRecord> parse_chunk_index(Cursor c) {
  ChunkIndexRecord e;
  e.start_time = c.u64();
  e.end_time = c.u64();
  e.offset = c.u64();
  e.length = c.u64();
  Cursor map = c.sub32();
  if (map.left() % 10 != 0) return std::nullopt;
  while (map.ok() && map.left() > 0) {
    const std::uint16_t channel = map.u16();
    e.index_offsets.emplace_back(channel, map.u64());
  }
  e.index_length = c.u64();
  e.compression = c.str();
  e.compressed = c.u64();
  e.uncompressed = c.u64();
  if (!c.ok() || !map.ok()) return std::nullopt;
  return e;
}

/// Parses a Statistics body into `info` (counts) and per-channel counts.
bool parse_statistics(Cursor c, FileInfo& info, std::map<std::uint16_t, std::uint64_t>& counts) {
  info.messages = c.u64();
  (void)c.u16();  // schemas
  (void)c.u32();  // channels
  (void)c.u32();  // attachments
  (void)c.u32();  // metadata
  info.chunks = c.u32();
  const std::uint64_t start = c.u64();
  const std::uint64_t end = c.u64();
  Cursor map = c.sub32();
  if (map.left() % 10 != 0) return false;
  while (map.ok() && map.left() > 0) {
    const std::uint16_t channel = map.u16();
    counts[channel] = map.u64();
  }
  if (!c.ok() || !map.ok()) return false;
  if (info.messages > 0) {
    info.start = from_wire_ns(start);
    info.end = from_wire_ns(end);
  }
  return true;
}

/// Per-channel log time ranges from the message indexes a chunk index points at.
void tally_indexes(File& file, const ChunkIndexRecord& e, std::map<std::uint16_t, Tally>& out,
                   ByteBuffer& buf) {
  const std::uint64_t region = e.offset + e.length;
  if (e.index_offsets.empty() || region < e.offset || e.index_length > kMaxIndexBytes ||
      !file.read(region, e.index_length, buf)) {
    return;
  }
  for (const auto& [channel, offset] : e.index_offsets) {
    if (offset < region || offset - region >= buf.size()) continue;
    Cursor c(buf.view().subspan(static_cast<std::size_t>(offset - region)));
    if (c.u8() != detail::kOpMessageIndex) continue;
    Cursor body(c.take(c.u64()));
    std::uint16_t id = 0;
    Tally t;
    if (c.ok() && tally_message_index(body, id, t) && id == channel) out[id].merge(t);
  }
}

/// Reads the summary at [footer.summary_start, footer.pos) into `info` and `chunks`; false when
/// it is unusable (then the data section is scanned instead).
bool load_summary(File& file, const Footer& f, std::uint64_t header_end, FileInfo& info,
                  std::vector<ChunkIndexRecord>& chunks) {
  if (f.summary_start < header_end || f.summary_start > f.pos ||
      f.pos - f.summary_start > kMaxSummaryBytes) {
    return false;
  }
  const std::uint64_t size = f.pos - f.summary_start;
  ByteBuffer buf;
  if (!file.read(f.summary_start, size + kFooterCrcPrefix, buf)) return false;
  if (f.crc != 0 && detail::crc32(buf.data(), buf.size()) != f.crc) return false;
  Cursor c(buf.view().first(static_cast<std::size_t>(size)));
  bool has_statistics = false;
  std::map<std::uint16_t, std::uint64_t> counts;
  while (c.left() > 0) {
    const std::uint8_t op = c.u8();
    Cursor body(c.take(c.u64()));
    if (!c.ok()) return false;
    if (op == detail::kOpSchema) add_schema(info, parse_schema(body));
    if (op == detail::kOpChannel) add_channel(info, parse_channel(body));
    if (op == detail::kOpStatistics) {
      if (has_statistics || !parse_statistics(body, info, counts)) return false;
      has_statistics = true;
    }
    if (op == detail::kOpChunkIndex) {
      auto e = parse_chunk_index(body);
      if (!e) return false;
      chunks.push_back(std::move(*e));
    }
  }
  if (!has_statistics) return false;
  std::map<std::uint16_t, Tally> tallies;
  for (const auto& e : chunks) {
    info.compressions.insert(e.compression);
    info.compressed_bytes += e.compressed;
    info.uncompressed_bytes += e.uncompressed;
    tally_indexes(file, e, tallies, buf);
  }
  if (!file.io_error().empty()) return false;
  apply_tallies(info, tallies, false);
  for (auto& [id, ci] : info.channels) {
    if (!counts.empty()) {
      auto it = counts.find(id);
      ci.messages = it == counts.end() ? 0 : it->second;
    } else {
      auto it = tallies.find(id);
      ci.messages = it == tallies.end() ? 0 : it->second.count;
    }
  }
  return true;
}

/// Filters messages and hands them to the callback; knows the channels met while reading.
class Delivery {
 public:
  Delivery(const FileInfo& info, const ReadOptions& options, const MessageCallback& callback,
           ReadStats& stats)
      : info_(info), options_(options), callback_(callback), stats_(stats) {}

  bool stopped() const noexcept { return stopped_; }

  /// A Schema or Channel record (inside or outside a chunk).
  void learn(std::uint8_t op, Cursor c) {
    if (op == detail::kOpSchema) {
      auto s = parse_schema(c);
      if (s && info_.schemas.count(s->id) == 0) extra_schemas_.try_emplace(s->id, std::move(*s));
    } else if (op == detail::kOpChannel) {
      auto ch = parse_channel(c);
      if (ch && info_.channels.count(ch->id) == 0) {
        extra_channels_.try_emplace(ch->id, std::move(*ch));
      }
    }
  }

  /// A Message record body; false when the callback asked to stop.
  bool message(Cursor c) {
    const MessageHead m = parse_message_head(c);
    if (!c.ok()) return true;
    const Channel* ch = channel(m.channel_id);
    if (ch == nullptr || !selected(*ch) || !in_range(m.log_time, m.log_time)) return true;
    MessageRecord rec;
    rec.channel = ch;
    rec.schema = schema(ch->schema_id);
    rec.sequence = m.sequence;
    rec.log_time = from_wire_ns(m.log_time);
    rec.publish_time = from_wire_ns(m.publish_time);
    rec.data = c.take(c.left());
    ++stats_.messages;
    stopped_ = !callback_(rec);
    return !stopped_;
  }

  /// Whether messages logged in [first, last] may be selected.
  bool in_range(std::uint64_t first, std::uint64_t last) const {
    if (options_.start && from_wire_ns(last) < *options_.start) return false;
    if (options_.end && from_wire_ns(first) >= *options_.end) return false;
    return true;
  }

  /// Whether a chunk holding these channels (empty = unknown) may hold a selected message.
  bool any_selected(const std::vector<std::uint16_t>& channels) const {
    if (channels.empty() || options_.topics.empty()) return true;
    for (const std::uint16_t id : channels) {
      const Channel* ch = channel(id);
      if (ch == nullptr || selected(*ch)) return true;
    }
    return false;
  }

 private:
  const Channel* channel(std::uint16_t id) const {
    if (auto it = info_.channels.find(id); it != info_.channels.end()) return &it->second.channel;
    if (auto it = extra_channels_.find(id); it != extra_channels_.end()) return &it->second;
    return nullptr;
  }
  const Schema* schema(std::uint16_t id) const {
    if (id == 0) return nullptr;
    if (auto it = info_.schemas.find(id); it != info_.schemas.end()) return &it->second;
    if (auto it = extra_schemas_.find(id); it != extra_schemas_.end()) return &it->second;
    return nullptr;
  }
  bool selected(const Channel& ch) const {
    return options_.topics.empty() || options_.topics.count(ch.topic) != 0;
  }

  const FileInfo& info_;
  const ReadOptions& options_;
  const MessageCallback& callback_;
  ReadStats& stats_;
  std::map<std::uint16_t, Schema> extra_schemas_;
  std::map<std::uint16_t, Channel> extra_channels_;
  bool stopped_ = false;
};

/// Delivers the messages of one chunk; counts it corrupt when it cannot be used.
Status read_chunk(File& file, const RecordHead& r, ChunkLoader& loader, Delivery& d,
                  ReadStats& stats) {
  const auto head = read_chunk_head(file, r);
  if (!head) {
    ++stats.corrupt_chunks;
    return {};
  }
  if (!d.in_range(head->start_time, head->end_time)) return {};
  bool io_failed = false;
  const auto records = loader.load(file, *head, io_failed);
  if (io_failed) return Error{file.io_error()};
  if (!records) {
    ++stats.corrupt_chunks;
    return {};
  }
  const bool whole = for_each_record(*records, [&](std::uint8_t op, Cursor c) {
    if (op == detail::kOpMessage) return d.message(c);
    d.learn(op, c);
    return true;
  });
  if (!whole) ++stats.corrupt_chunks;
  return {};
}

}  // namespace

Result<Reader> Reader::open(const std::filesystem::path& path) {
  File file;
  if (Status s = file.open(path); !s.ok()) return s.error();
  const std::string name = path.string();
  if (file.size() == 0) return Error{"mcap: " + name + " is empty (0 bytes), not an MCAP file"};
  const auto magic = file.peek(0, detail::kMagic.size());
  if (magic.empty() || std::memcmp(magic.data(), detail::kMagic.data(), magic.size()) != 0) {
    return Error{"mcap: " + name + " is not an MCAP file (bad magic at offset 0)"};
  }
  RecordHead h;
  if (!record_at(file, detail::kMagic.size(), file.size(), h)) {
    return Error{"mcap: " + name + ": the header record at offset 8 is cut off (file of " +
                 std::to_string(file.size()) + " bytes)"};
  }
  if (h.op != detail::kOpHeader) {
    return Error{"mcap: " + name +
                 ": expected the header record (opcode 0x01) at offset 8, found " + hex(h.op)};
  }
  ByteBuffer body;
  Reader reader;
  if (!file.read(h.body(), h.length, body)) return Error{file.io_error()};
  Cursor c(body.view());
  reader.info_.profile = c.str();
  reader.info_.library = c.str();
  if (!c.ok()) return Error{"mcap: " + name + ": malformed header record at offset 8"};
  reader.path_ = path;
  reader.info_.file_bytes = file.size();
  reader.data_begin_ = h.end();

  const auto footer = read_footer(file, h.end());
  reader.info_.truncated = !footer;
  if (footer && footer->summary_start != 0) {
    FileInfo info = reader.info_;
    std::vector<ChunkIndexRecord> chunks;
    if (load_summary(file, *footer, h.end(), info, chunks)) {
      info.has_summary = true;
      reader.info_ = std::move(info);
      reader.data_limit_ = footer->summary_start;
      for (auto& e : chunks) {
        IndexedChunk& ic = reader.chunk_index_[e.offset];
        ic.start_time = e.start_time;
        ic.end_time = e.end_time;
        for (const auto& [id, offset] : e.index_offsets) ic.channels.push_back(id);
      }
      return reader;
    }
  }
  Scanner scanner(file, reader.info_);
  auto stop = scanner.run(h.end(), footer ? footer->pos : file.size(), footer.has_value());
  if (!stop.ok()) return stop.error();
  reader.data_limit_ = *stop;
  return reader;
}

Result<ReadStats> Reader::read(const ReadOptions& options,
                               const MessageCallback& on_message) const {
  File file;
  if (Status s = file.open(path_); !s.ok()) return s.error();
  ReadStats stats;
  Delivery d(info_, options, on_message, stats);
  ChunkLoader loader;
  ByteBuffer body;
  const std::uint64_t limit = std::min(data_limit_, file.size());
  std::uint64_t pos = data_begin_;
  RecordHead r;
  while (!d.stopped() && record_at(file, pos, limit, r)) {
    pos = r.end();
    if (r.op == detail::kOpDataEnd || r.op == detail::kOpFooter) break;
    if (r.op == detail::kOpChunk) {
      if (auto it = chunk_index_.find(r.pos); it != chunk_index_.end()) {
        const IndexedChunk& ic = it->second;
        if (!d.in_range(ic.start_time, ic.end_time) || !d.any_selected(ic.channels)) continue;
      }
      if (Status s = read_chunk(file, r, loader, d, stats); !s.ok()) return s.error();
      continue;
    }
    if (r.op != detail::kOpMessage && r.op != detail::kOpSchema && r.op != detail::kOpChannel) {
      continue;  // message indexes, unknown records
    }
    if (!file.read(r.body(), r.length, body)) break;
    if (r.op == detail::kOpMessage) {
      (void)d.message(Cursor(body.view()));
    } else {
      d.learn(r.op, Cursor(body.view()));
    }
  }
  if (!file.io_error().empty()) return Error{file.io_error()};
  return stats;
}

}  // namespace evfuse::io::mcap
