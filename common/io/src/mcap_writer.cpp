// MCAP writer. Layout: magic, Header, then per chunk [Schema/Channel records added since the last
// chunk] Chunk, one MessageIndex per channel in it; on close DataEnd, the summary (Schema,
// Channel, Statistics, ChunkIndex groups), one SummaryOffset per group, Footer, magic. Each chunk
// goes out in one writev() so a killed process leaves whole chunks behind; schemas and channels
// sit outside chunks (in the data section before their first message) and are repeated in the
// summary for indexed readers.

#include <fcntl.h>
#include <sys/uio.h>
#include <unistd.h>
#include <zstd.h>

#include <cerrno>
#include <cstring>
#include <limits>
#include <utility>

#include "evfuse/io/mcap.hpp"
#include "mcap_format.hpp"

namespace evfuse::io::mcap {
namespace {

using detail::begin_record;
using detail::ByteBuffer;
using detail::end_record;

constexpr std::size_t kMaxChunkReserve = std::size_t{256} << 20;

/// Per-channel state: the open chunk's message index and the file's message count.
struct ChannelState {
  std::vector<std::pair<std::uint64_t, std::uint64_t>> index;  // (log_time, offset in chunk)
  std::uint64_t messages = 0;
};

/// What the summary needs to know about a written chunk.
struct ChunkIndexEntry {
  std::uint64_t start_time = 0;
  std::uint64_t end_time = 0;
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  std::vector<std::pair<std::uint16_t, std::uint64_t>> index_offsets;
  std::uint64_t index_length = 0;
  std::uint64_t compressed = 0;
  std::uint64_t uncompressed = 0;
  bool packed = false;  ///< compressed with the file's compression (else stored as "")
};

void store_u16(std::byte* p, std::uint16_t v) noexcept {
  p[0] = std::byte(v & 0xFF);
  p[1] = std::byte(v >> 8);
}
void store_u32(std::byte* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = std::byte((v >> (8 * i)) & 0xFF);
}
void store_u64(std::byte* p, std::uint64_t v) noexcept {
  for (int i = 0; i < 8; ++i) p[i] = std::byte((v >> (8 * i)) & 0xFF);
}

void put_schema(ByteBuffer& b, const Schema& s) {
  const std::size_t at = begin_record(b, detail::kOpSchema);
  b.put_u16(s.id);
  b.put_str(s.name);
  b.put_str(s.encoding);
  b.put_str(s.data);
  end_record(b, at);
}

void put_channel(ByteBuffer& b, const Channel& c) {
  const std::size_t at = begin_record(b, detail::kOpChannel);
  b.put_u16(c.id);
  b.put_u16(c.schema_id);
  b.put_str(c.topic);
  b.put_str(c.message_encoding);
  std::size_t map_bytes = 0;
  for (const auto& [k, v] : c.metadata) map_bytes += 8 + k.size() + v.size();
  b.put_u32(static_cast<std::uint32_t>(map_bytes));
  for (const auto& [k, v] : c.metadata) {
    b.put_str(k);
    b.put_str(v);
  }
  end_record(b, at);
}

void put_chunk_index(ByteBuffer& b, const ChunkIndexEntry& e, const std::string& packed_name) {
  static const std::string kStored;
  const std::size_t at = begin_record(b, detail::kOpChunkIndex);
  b.put_u64(e.start_time);
  b.put_u64(e.end_time);
  b.put_u64(e.offset);
  b.put_u64(e.length);
  b.put_u32(static_cast<std::uint32_t>(10 * e.index_offsets.size()));
  for (const auto& [channel, offset] : e.index_offsets) {
    b.put_u16(channel);
    b.put_u64(offset);
  }
  b.put_u64(e.index_length);
  b.put_str(e.packed ? packed_name : kStored);
  b.put_u64(e.compressed);
  b.put_u64(e.uncompressed);
  end_record(b, at);
}

std::string errno_text() { return std::strerror(errno); }

}  // namespace

std::string compression_name(Compression compression) {
  return compression == Compression::kZstd ? "zstd" : "";
}

Result<Compression> parse_compression(const std::string& name) {
  if (name == "none" || name.empty()) return Compression::kNone;
  if (name == "zstd") return Compression::kZstd;
  return Error{"mcap: unknown compression '" + name + "' (expected none or zstd)"};
}

struct Writer::Impl {
  std::filesystem::path path;
  WriterOptions options;
  std::string compression;  // as written in chunk records
  int fd = -1;
  WriterStats* stats = nullptr;
  ZSTD_CCtx* cctx = nullptr;
  ByteBuffer pending;           // small records not written yet (schemas, channels, the summary)
  ByteBuffer chunk;             // records of the open chunk
  std::uint32_t chunk_crc = 0;  // CRC32 of `chunk` so far (when options.chunk_crc)
  ByteBuffer packed;            // the open chunk compressed
  bool chunk_packed = false;    // the closing chunk is compressed (else stored)
  ByteBuffer head;              // the chunk record up to its records field
  ByteBuffer tail;              // the message indexes after the chunk
  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  std::vector<ChannelState> channel_state;
  std::vector<std::uint16_t> chunk_channels;  // channels of the open chunk, first use order
  std::uint64_t chunk_start = 0;
  std::uint64_t chunk_end = 0;
  std::uint64_t first_time = 0;
  std::uint64_t last_time = 0;
  std::vector<ChunkIndexEntry> chunk_indexes;
  bool closed = false;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    if (cctx != nullptr) ZSTD_freeCCtx(cctx);
    if (fd >= 0) ::close(fd);
  }

  Error io_error(const std::string& what) const {
    return Error{"mcap: " + what + " " + path.string() + " at offset " +
                 std::to_string(stats->file_bytes) + ": " + errno_text()};
  }

  /// Writes every byte of the iovecs (retrying short writes).
  Status write_all(iovec* iov, int count) {
    std::uint64_t total = 0;
    for (int i = 0; i < count; ++i) total += iov[i].iov_len;
    while (count > 0) {
      const ssize_t n = ::writev(fd, iov, count);
      if (n < 0) {
        if (errno == EINTR) continue;
        return io_error("write failed on");
      }
      auto left = static_cast<std::size_t>(n);
      while (count > 0 && left >= iov->iov_len) {
        left -= iov->iov_len;
        ++iov;
        --count;
      }
      if (count > 0) {
        iov->iov_base = static_cast<char*>(iov->iov_base) + left;
        iov->iov_len -= left;
      }
    }
    stats->file_bytes += total;
    return {};
  }

  Status write_pending() {
    if (pending.empty()) return {};
    iovec iov{pending.data(), pending.size()};
    Status s = write_all(&iov, 1);
    pending.clear();
    return s;
  }

  void append_message(const MessageView& m) {
    const std::size_t record =
        detail::kRecordPrefix + detail::kMessageFixed + m.data.size() + m.zero_padding;
    const std::uint64_t offset = chunk.size();
    const std::uint64_t log_time = to_wire_ns(m.log_time);
    std::byte* p = chunk.grow(record);
    p[0] = std::byte{detail::kOpMessage};
    store_u64(p + 1, record - detail::kRecordPrefix);
    store_u16(p + 9, m.channel_id);
    store_u32(p + 11, m.sequence);
    store_u64(p + 15, log_time);
    store_u64(p + 23, to_wire_ns(m.publish_time));
    p += detail::kRecordPrefix + detail::kMessageFixed;
    if (!m.data.empty()) std::memcpy(p, m.data.data(), m.data.size());
    if (m.zero_padding != 0) std::memset(p + m.data.size(), 0, m.zero_padding);
    if (options.chunk_crc) {  // running CRC: the zero tail costs O(log n), not a pass over it
      const std::size_t head_and_data = record - m.zero_padding;
      chunk_crc = detail::crc32(p - detail::kRecordPrefix - detail::kMessageFixed, head_and_data,
                                chunk_crc);
      chunk_crc = detail::crc32_zeros(chunk_crc, m.zero_padding);
    }

    ChannelState& cs = channel_state[m.channel_id];
    if (cs.index.empty()) chunk_channels.push_back(m.channel_id);
    cs.index.emplace_back(log_time, offset);
    ++cs.messages;
    const bool first_in_chunk = offset == 0;
    chunk_start = first_in_chunk ? log_time : std::min(chunk_start, log_time);
    chunk_end = first_in_chunk ? log_time : std::max(chunk_end, log_time);
    const bool first_in_file = stats->messages == 0;
    first_time = first_in_file ? log_time : std::min(first_time, log_time);
    last_time = first_in_file ? log_time : std::max(last_time, log_time);
    ++stats->messages;
    stats->uncompressed_bytes += record;
  }

  /// A probe of the chunk's first 64 KiB: false when it compresses to more than 90 % (camera
  /// images, noise): compressing the whole chunk would cost ~3 ms per MB for nothing.
  bool worth_compressing() {
    if (!options.store_incompressible) return true;
    constexpr std::size_t kProbe = 64u << 10;
    if (chunk.size() < 2 * kProbe) return true;
    packed.resize_uninit(ZSTD_compressBound(kProbe));
    const std::size_t n = ZSTD_compress2(cctx, packed.data(), packed.size(), chunk.data(), kProbe);
    return ZSTD_isError(n) || n * 10 <= kProbe * 9;
  }

  /// Compresses the open chunk into `packed` (or leaves it as is); returns the records field.
  Result<std::span<const std::byte>> pack_chunk() {
    chunk_packed = false;
    if (options.compression == Compression::kNone || !worth_compressing()) return chunk.view();
    packed.resize_uninit(ZSTD_compressBound(chunk.size()));
    const std::size_t n =
        ZSTD_compress2(cctx, packed.data(), packed.size(), chunk.data(), chunk.size());
    if (ZSTD_isError(n)) {
      return Error{"mcap: zstd compression failed for " + path.string() + " at offset " +
                   std::to_string(stats->file_bytes) + ": " + ZSTD_getErrorName(n)};
    }
    packed.resize_uninit(n);
    chunk_packed = true;
    return packed.view();
  }

  void put_chunk_head(std::span<const std::byte> records, std::uint32_t crc) {
    head.clear();
    head.put_u8(detail::kOpChunk);
    const std::size_t name = chunk_packed ? compression.size() : 0;
    head.put_u64(8 + 8 + 8 + 4 + 4 + name + 8 + records.size());
    head.put_u64(chunk_start);
    head.put_u64(chunk_end);
    head.put_u64(chunk.size());
    head.put_u32(crc);
    head.put_str(chunk_packed ? compression : std::string());
    head.put_u64(records.size());
  }

  /// The message indexes after the chunk; fills the entry's offsets (the chunk starts at
  /// entry.offset and is entry.length long).
  void put_message_indexes(ChunkIndexEntry& entry) {
    tail.clear();
    entry.index_offsets.reserve(chunk_channels.size());
    for (const std::uint16_t id : chunk_channels) {
      entry.index_offsets.emplace_back(id, entry.offset + entry.length + tail.size());
      const auto& index = channel_state[id].index;
      const std::size_t at = begin_record(tail, detail::kOpMessageIndex);
      tail.put_u16(id);
      tail.put_u32(static_cast<std::uint32_t>(16 * index.size()));
      for (const auto& [time, offset] : index) {
        tail.put_u64(time);
        tail.put_u64(offset);
      }
      end_record(tail, at);
    }
    entry.index_length = tail.size();
  }

  Status close_chunk() {
    if (chunk.empty()) return {};
    const std::uint32_t crc = options.chunk_crc ? chunk_crc : 0;
    auto records = pack_chunk();
    if (!records.ok()) return records.error();
    put_chunk_head(*records, crc);
    ChunkIndexEntry entry;
    entry.start_time = chunk_start;
    entry.end_time = chunk_end;
    entry.offset = stats->file_bytes + pending.size();
    entry.length = head.size() + records->size();
    entry.compressed = records->size();
    entry.uncompressed = chunk.size();
    entry.packed = chunk_packed;
    put_message_indexes(entry);
    iovec iov[4] = {{pending.data(), pending.size()},
                    {head.data(), head.size()},
                    {const_cast<std::byte*>(records->data()), records->size()},
                    {tail.data(), tail.size()}};
    if (Status s = write_all(iov, 4); !s.ok()) return s;
    pending.clear();
    if (options.sync_chunks && ::fdatasync(fd) != 0) return io_error("fdatasync failed on");
    chunk_indexes.push_back(std::move(entry));
    for (const std::uint16_t id : chunk_channels) channel_state[id].index.clear();
    chunk_channels.clear();
    chunk.clear();
    chunk_crc = 0;
    ++stats->chunks;
    return {};
  }

  void put_statistics() {
    const std::size_t at = begin_record(pending, detail::kOpStatistics);
    pending.put_u64(stats->messages);
    pending.put_u16(static_cast<std::uint16_t>(schemas.size()));
    pending.put_u32(static_cast<std::uint32_t>(channels.size()));
    pending.put_u32(0);  // attachments
    pending.put_u32(0);  // metadata
    pending.put_u32(static_cast<std::uint32_t>(chunk_indexes.size()));
    pending.put_u64(first_time);
    pending.put_u64(last_time);
    pending.put_u32(static_cast<std::uint32_t>(10 * channels.size()));
    for (std::size_t i = 0; i < channels.size(); ++i) {
      pending.put_u16(channels[i].id);
      pending.put_u64(channel_state[i].messages);
    }
    end_record(pending, at);
  }

  /// DataEnd, summary groups, summary offsets, footer, magic: all into `pending`.
  void put_summary() {
    {
      const std::size_t at = begin_record(pending, detail::kOpDataEnd);
      pending.put_u32(0);  // data section CRC not computed
      end_record(pending, at);
    }
    const std::uint64_t base = stats->file_bytes;
    const std::size_t summary_at = pending.size();
    struct Group {
      std::uint8_t op;
      std::size_t start;
      std::size_t length;
    };
    std::vector<Group> groups;
    auto group = [&](std::uint8_t op, auto&& body) {
      const std::size_t start = pending.size();
      body();
      if (pending.size() != start) groups.push_back({op, start, pending.size() - start});
    };
    group(detail::kOpSchema, [&] {
      for (const Schema& s : schemas) put_schema(pending, s);
    });
    group(detail::kOpChannel, [&] {
      for (const Channel& c : channels) put_channel(pending, c);
    });
    group(detail::kOpStatistics, [&] { put_statistics(); });
    group(detail::kOpChunkIndex, [&] {
      for (const auto& e : chunk_indexes) put_chunk_index(pending, e, compression);
    });
    const std::size_t offsets_at = pending.size();
    for (const Group& g : groups) {
      const std::size_t at = begin_record(pending, detail::kOpSummaryOffset);
      pending.put_u8(g.op);
      pending.put_u64(base + g.start);
      pending.put_u64(g.length);
      end_record(pending, at);
    }
    pending.put_u8(detail::kOpFooter);
    pending.put_u64(detail::kFooterBody);
    pending.put_u64(base + summary_at);
    pending.put_u64(base + offsets_at);
    pending.put_u32(detail::crc32(pending.data() + summary_at, pending.size() - summary_at));
    pending.append(detail::kMagic.data(), detail::kMagic.size());
  }

  Status finish() {
    if (Status s = close_chunk(); !s.ok()) return s;
    put_summary();
    if (Status s = write_pending(); !s.ok()) return s;
    if (options.sync_chunks && ::fdatasync(fd) != 0) return io_error("fdatasync failed on");
    const int fd_to_close = std::exchange(fd, -1);
    if (::close(fd_to_close) != 0) return io_error("close failed on");
    return {};
  }
};

Writer::Writer(std::unique_ptr<Impl> impl, std::filesystem::path path)
    : impl_(std::move(impl)), path_(std::move(path)) {
  impl_->stats = &stats_;
}

Writer::~Writer() {
  if (impl_) (void)close();
}

Result<std::unique_ptr<Writer>> Writer::open(const std::filesystem::path& path,
                                             const WriterOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->options = options;
  impl->compression = compression_name(options.compression);
  if (options.compression == Compression::kZstd) {
    impl->cctx = ZSTD_createCCtx();
    if (impl->cctx == nullptr)
      return Error{"mcap: cannot create a zstd context for " + path.string()};
    const std::size_t r =
        ZSTD_CCtx_setParameter(impl->cctx, ZSTD_c_compressionLevel, options.zstd_level);
    if (ZSTD_isError(r)) {
      return Error{"mcap: zstd level " + std::to_string(options.zstd_level) + " rejected for " +
                   path.string() + ": " + ZSTD_getErrorName(r)};
    }
  }
  impl->fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (impl->fd < 0) return Error{"mcap: cannot create " + path.string() + ": " + errno_text()};
  const std::size_t reserve = std::min(options.chunk_size, kMaxChunkReserve) + 4096;
  impl->chunk.reserve(reserve);
  if (options.compression == Compression::kZstd) impl->packed.reserve(ZSTD_compressBound(reserve));
  impl->pending.reserve(64 << 10);

  std::unique_ptr<Writer> writer(new Writer(std::move(impl), path));
  ByteBuffer& b = writer->impl_->pending;
  b.append(detail::kMagic.data(), detail::kMagic.size());
  const std::size_t at = begin_record(b, detail::kOpHeader);
  b.put_str(options.profile);
  b.put_str(options.library);
  end_record(b, at);
  if (Status s = writer->impl_->write_pending(); !s.ok()) return s.error();
  return writer;
}

Result<std::uint16_t> Writer::add_schema(const std::string& name, const std::string& encoding,
                                         const std::string& data) {
  Impl& m = *impl_;
  if (m.closed) return Error{"mcap: add_schema after close on " + path_.string()};
  if (m.schemas.size() >= std::numeric_limits<std::uint16_t>::max()) {
    return Error{"mcap: too many schemas (65535) in " + path_.string()};
  }
  Schema s{static_cast<std::uint16_t>(m.schemas.size() + 1), name, encoding, data};
  put_schema(m.pending, s);
  m.schemas.push_back(std::move(s));
  return m.schemas.back().id;
}

Result<std::uint16_t> Writer::add_channel(std::uint16_t schema_id, const std::string& topic,
                                          const std::string& message_encoding,
                                          const std::map<std::string, std::string>& metadata) {
  Impl& m = *impl_;
  if (m.closed) return Error{"mcap: add_channel after close on " + path_.string()};
  if (schema_id > m.schemas.size()) {
    return Error{"mcap: channel '" + topic + "' refers to unknown schema id " +
                 std::to_string(schema_id) + " in " + path_.string()};
  }
  if (m.channels.size() > std::numeric_limits<std::uint16_t>::max()) {
    return Error{"mcap: too many channels (65536) in " + path_.string()};
  }
  Channel c{static_cast<std::uint16_t>(m.channels.size()), schema_id, topic, message_encoding,
            metadata};
  put_channel(m.pending, c);
  m.channels.push_back(std::move(c));
  m.channel_state.emplace_back();
  return m.channels.back().id;
}

Status Writer::write(const MessageView& message) {
  Impl& m = *impl_;
  if (m.closed) return Error{"mcap: write after close on " + path_.string()};
  if (message.channel_id >= m.channels.size()) {
    return Error{"mcap: unknown channel id " + std::to_string(message.channel_id) + " for " +
                 path_.string()};
  }
  const std::size_t record =
      detail::kRecordPrefix + detail::kMessageFixed + message.data.size() + message.zero_padding;
  if (!m.chunk.empty() && m.chunk.size() + record > m.options.chunk_size) {
    if (Status s = m.close_chunk(); !s.ok()) return s;
  }
  m.append_message(message);
  if (m.chunk.size() >= m.options.chunk_size) return m.close_chunk();
  return {};
}

Status Writer::flush() {
  Impl& m = *impl_;
  if (m.closed) return {};
  if (Status s = m.close_chunk(); !s.ok()) return s;
  return m.write_pending();
}

Status Writer::close() {
  Impl& m = *impl_;
  if (m.closed) return {};
  m.closed = true;
  return m.finish();
}

}  // namespace evfuse::io::mcap
