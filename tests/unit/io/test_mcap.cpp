// MCAP writer/reader: round trips with filters, the byte layout checked by hand, files cut at
// every length, CRC-damaged and lz4 chunks, hand-made files (top-level messages, channels
// inside chunks, unknown records), recover() and a SIGKILLed writer.

#include "evfuse/io/mcap.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace evfuse::io::mcap {
namespace {

namespace fs = std::filesystem;

using Bytes = std::vector<std::uint8_t>;

/// One message as written and as expected back.
struct Msg {
  std::uint16_t channel = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log = 0;
  std::uint64_t publish = 0;
  std::vector<std::byte> data;
  bool operator==(const Msg&) const = default;
};

std::ostream& operator<<(std::ostream& os, const Msg& m) {
  return os << "{ch " << m.channel << " seq " << m.sequence << " t " << m.log << " "
            << m.data.size() << " B}";
}

/// Test names start with "mcap" so that `ctest -R mcap` selects them.
class mcap : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "evfuse-mcap-XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

constexpr std::uint64_t kT0 = 1'700'000'000'000'000'000ull;

/// `n` messages over channels 0..2 with sizes 0..299 and position-dependent bytes.
std::vector<Msg> make_messages(std::size_t n) {
  std::vector<Msg> out;
  for (std::size_t i = 0; i < n; ++i) {
    Msg m;
    m.channel = static_cast<std::uint16_t>(i % 3);
    m.sequence = static_cast<std::uint32_t>(2 * i + 1);
    m.log = kT0 + 1000 * i;
    m.publish = m.log + 7;
    m.data.resize((i * 37) % 300);
    for (std::size_t k = 0; k < m.data.size(); ++k) {
      m.data[k] = static_cast<std::byte>((i * 31 + k * 7 + m.channel) & 0xFF);
    }
    out.push_back(std::move(m));
  }
  return out;
}

const std::vector<std::string> kTopics = {"/camera/image", "/events", "/log"};

/// Writes three channels (two schemas, the third channel without) and `msgs`.
WriterStats write_file(const fs::path& path, const WriterOptions& options,
                       const std::vector<Msg>& msgs) {
  auto w = Writer::open(path, options);
  EXPECT_TRUE(w.ok()) << (w.ok() ? "" : w.error().message);
  if (!w.ok()) return {};
  Writer& writer = **w;
  EXPECT_EQ(*writer.add_schema("evfuse::Image", "omgidl", "struct Image { octet data[]; };"), 1);
  EXPECT_EQ(*writer.add_schema("evfuse::Events", "omgidl", "struct Events {};"), 2);
  EXPECT_EQ(*writer.add_channel(1, kTopics[0], "cdr", {{"frame_id", "cam0"}}), 0);
  EXPECT_EQ(*writer.add_channel(2, kTopics[1], "cdr"), 1);
  EXPECT_EQ(*writer.add_channel(0, kTopics[2], "json"), 2);
  for (const Msg& m : msgs) {
    MessageView v;
    v.channel_id = m.channel;
    v.sequence = m.sequence;
    v.log_time = from_wire_ns(m.log);
    v.publish_time = from_wire_ns(m.publish);
    v.data = m.data;
    EXPECT_TRUE(writer.write(v).ok());
  }
  EXPECT_TRUE(writer.close().ok());
  return writer.stats();
}

/// Every message read() delivers, with its stats.
struct ReadAll {
  std::vector<Msg> msgs;
  ReadStats stats;
  bool ok = false;
};

ReadAll read_all(const Reader& reader, const ReadOptions& options = {}) {
  ReadAll out;
  auto r = reader.read(options, [&](const MessageRecord& rec) {
    Msg m;
    m.channel = rec.channel->id;
    m.sequence = rec.sequence;
    m.log = to_wire_ns(rec.log_time);
    m.publish = to_wire_ns(rec.publish_time);
    m.data.assign(rec.data.begin(), rec.data.end());
    out.msgs.push_back(std::move(m));
    return true;
  });
  out.ok = r.ok();
  if (r.ok()) out.stats = *r;
  return out;
}

Bytes read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& p, const std::uint8_t* data, std::size_t n) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n));
}

std::uint64_t le(const Bytes& b, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | b.at(at + static_cast<std::size_t>(i));
  return v;
}

/// Bitwise CRC32 (zlib), independent of the library's table version.
std::uint32_t crc32_bitwise(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
  }
  return ~c;
}

/// The top-level records of a file as parsed by hand; chunk message counts from the message
/// indexes after each chunk.
struct Layout {
  struct Record {
    std::uint8_t op;
    std::size_t pos;
    std::size_t end;
  };
  struct Chunk {
    std::size_t pos;
    std::size_t end;
    std::size_t messages = 0;
  };
  std::vector<Record> records;
  std::vector<Chunk> chunks;
};

Layout parse_layout(const Bytes& b) {
  Layout out;
  std::size_t pos = 8;
  while (pos + 9 <= b.size()) {
    const auto op = b[pos];
    const std::size_t end = pos + 9 + le(b, pos + 1, 8);
    if (end > b.size()) break;
    out.records.push_back({op, pos, end});
    if (op == 0x06) out.chunks.push_back({pos, end});
    if (op == 0x07 && !out.chunks.empty()) out.chunks.back().messages += le(b, pos + 11, 4) / 16;
    pos = end;
  }
  return out;
}

std::vector<Msg> select(const std::vector<Msg>& all, auto&& keep) {
  std::vector<Msg> out;
  for (const Msg& m : all) {
    if (keep(m)) out.push_back(m);
  }
  return out;
}

class RoundTrip : public mcap, public ::testing::WithParamInterface<Compression> {};

TEST_P(RoundTrip, InfoAndMessagesAndFilters) {
  const fs::path path = dir_ / "rt.mcap";
  const auto msgs = make_messages(1000);
  WriterOptions opt;
  opt.compression = GetParam();
  opt.chunk_size = 4096;
  opt.profile = "x-evfuse";
  const WriterStats ws = write_file(path, opt, msgs);
  EXPECT_EQ(ws.messages, 1000u);
  EXPECT_GT(ws.chunks, 20u);
  EXPECT_EQ(ws.file_bytes, fs::file_size(path));
  std::uint64_t record_bytes = 0;
  for (const Msg& m : msgs) record_bytes += 9 + 22 + m.data.size();
  EXPECT_EQ(ws.uncompressed_bytes, record_bytes);

  auto reader = Reader::open(path);
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  const FileInfo& info = reader->info();
  EXPECT_TRUE(info.has_summary);
  EXPECT_FALSE(info.truncated);
  EXPECT_EQ(info.skipped_bytes, 0u);
  EXPECT_EQ(info.profile, "x-evfuse");
  EXPECT_EQ(info.library, "evfuse");
  EXPECT_EQ(info.messages, 1000u);
  EXPECT_EQ(info.chunks, ws.chunks);
  EXPECT_EQ(info.file_bytes, ws.file_bytes);
  EXPECT_EQ(info.uncompressed_bytes, record_bytes);
  if (GetParam() == Compression::kZstd) {
    EXPECT_LT(info.compressed_bytes, record_bytes);
  } else {
    EXPECT_EQ(info.compressed_bytes, record_bytes);
  }
  EXPECT_EQ(info.compressions, std::set<std::string>{compression_name(GetParam())});
  ASSERT_EQ(info.start, from_wire_ns(kT0));
  ASSERT_EQ(info.end, from_wire_ns(kT0 + 999'000));
  ASSERT_EQ(info.schemas.size(), 2u);
  EXPECT_EQ(info.schemas.at(1).name, "evfuse::Image");
  EXPECT_EQ(info.schemas.at(2).data, "struct Events {};");
  ASSERT_EQ(info.channels.size(), 3u);
  for (std::uint16_t c = 0; c < 3; ++c) {
    const ChannelInfo& ci = info.channels.at(c);
    EXPECT_EQ(ci.channel.topic, kTopics[c]);
    EXPECT_EQ(ci.messages, c == 0 ? 334u : 333u);
    EXPECT_EQ(ci.first_log_time, from_wire_ns(kT0 + 1000 * c));
    EXPECT_EQ(ci.last_log_time, from_wire_ns(kT0 + 1000 * (c == 0 ? 999 : 996 + c)));
  }
  EXPECT_EQ(info.channels.at(0).channel.metadata.at("frame_id"), "cam0");
  EXPECT_EQ(info.channels.at(2).channel.schema_id, 0);
  EXPECT_EQ(info.channels.at(2).channel.message_encoding, "json");

  const ReadAll all = read_all(*reader);
  ASSERT_TRUE(all.ok);
  EXPECT_EQ(all.stats.corrupt_chunks, 0u);
  EXPECT_EQ(all.stats.messages, 1000u);
  EXPECT_EQ(all.msgs, msgs);

  ReadOptions topic;
  topic.topics = {"/events"};
  EXPECT_EQ(read_all(*reader, topic).msgs,
            select(msgs, [](const Msg& m) { return m.channel == 1; }));

  ReadOptions range;
  range.start = from_wire_ns(kT0 + 100'000);
  range.end = from_wire_ns(kT0 + 200'000);
  const auto in_range = [](const Msg& m) {
    return m.log >= kT0 + 100'000 && m.log < kT0 + 200'000;
  };
  const auto ranged = read_all(*reader, range);
  EXPECT_EQ(ranged.msgs.size(), 100u);
  EXPECT_EQ(ranged.msgs, select(msgs, in_range));

  range.topics = {"/log", "/camera/image"};
  EXPECT_EQ(read_all(*reader, range).msgs,
            select(msgs, [&](const Msg& m) { return m.channel != 1 && in_range(m); }));

  std::size_t seen = 0;
  auto stopped = reader->read({}, [&](const MessageRecord& rec) {
    EXPECT_NE(rec.schema == nullptr, rec.channel->id != 2);
    return ++seen < 5;
  });
  ASSERT_TRUE(stopped.ok());
  EXPECT_EQ(stopped->messages, 5u);
  EXPECT_EQ(seen, 5u);
}

INSTANTIATE_TEST_SUITE_P(mcap, RoundTrip,
                         ::testing::Values(Compression::kNone, Compression::kZstd));

TEST_F(mcap, ZeroPaddingReadsBackAsZeros) {
  const fs::path path = dir_ / "pad.mcap";
  auto w = Writer::open(path, {});
  ASSERT_TRUE(w.ok());
  const auto ch = (*w)->add_channel(0, "/pad", "raw");
  ASSERT_TRUE(ch.ok());
  std::vector<std::byte> data(10, std::byte{0xAB});
  MessageView v;
  v.channel_id = *ch;
  v.data = data;
  v.zero_padding = 1000;
  ASSERT_TRUE((*w)->write(v).ok());
  ASSERT_TRUE((*w)->close().ok());
  EXPECT_EQ((*w)->stats().uncompressed_bytes, 9u + 22u + 1010u);

  auto reader = Reader::open(path);
  ASSERT_TRUE(reader.ok());
  const ReadAll all = read_all(*reader);
  ASSERT_EQ(all.msgs.size(), 1u);
  const auto& got = all.msgs[0].data;
  ASSERT_EQ(got.size(), 1010u);
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i], i < 10 ? std::byte{0xAB} : std::byte{0}) << "byte " << i;
  }
}

// Incompressible chunks (camera noise) are stored, compressible ones compressed, in one file.
TEST_F(mcap, IncompressibleChunksAreStoredUncompressed) {
  const fs::path path = dir_ / "mixed.mcap";
  WriterOptions o;
  o.chunk_size = 256u << 10;
  auto w = Writer::open(path, o);
  ASSERT_TRUE(w.ok());
  const auto ch = (*w)->add_channel(0, "/m", "raw");
  ASSERT_TRUE(ch.ok());
  std::vector<std::byte> noise(300000), zeros(300000, std::byte{0});
  std::uint64_t x = 88172645463325252ull;
  for (auto& b : noise) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    b = static_cast<std::byte>(x);
  }
  for (const auto* d : {&noise, &zeros, &noise}) {
    MessageView v;
    v.channel_id = *ch;
    v.data = *d;
    ASSERT_TRUE((*w)->write(v).ok());
  }
  ASSERT_TRUE((*w)->close().ok());
  auto reader = Reader::open(path);
  ASSERT_TRUE(reader.ok());
  EXPECT_EQ(reader->info().compressions, (std::set<std::string>{"", "zstd"}));
  EXPECT_EQ(reader->info().chunks, 3u);
  EXPECT_LT(reader->info().compressed_bytes, 2 * 300000u + 10000u);
  const ReadAll all = read_all(*reader);
  EXPECT_EQ(all.stats.corrupt_chunks, 0u);
  ASSERT_EQ(all.msgs.size(), 3u);
  EXPECT_TRUE(std::equal(noise.begin(), noise.end(), all.msgs[0].data.begin()));
  EXPECT_TRUE(std::equal(zeros.begin(), zeros.end(), all.msgs[1].data.begin()));
}

// The writer's running chunk CRC extends over zero tails in O(log n): the reader's CRC check
// over the whole decompressed chunk must agree, for tails of every size class.
TEST_F(mcap, ChunkCrcCoversZeroTailsOfEverySize) {
  for (const Compression c : {Compression::kNone, Compression::kZstd}) {
    const fs::path path = dir_ / "tails.mcap";
    WriterOptions o;
    o.compression = c;
    o.chunk_size = 8u << 20;
    auto w = Writer::open(path, o);
    ASSERT_TRUE(w.ok());
    const auto ch = (*w)->add_channel(0, "/t", "raw");
    ASSERT_TRUE(ch.ok());
    const std::vector<std::size_t> tails = {0, 1, 7, 8, 15, 16, 255, 1000, 65536, (1u << 20) + 3};
    std::vector<std::byte> data(33, std::byte{0x5A});
    for (const std::size_t t : tails) {
      MessageView v;
      v.channel_id = *ch;
      v.data = data;
      v.zero_padding = t;
      ASSERT_TRUE((*w)->write(v).ok());
    }
    ASSERT_TRUE((*w)->close().ok());
    auto reader = Reader::open(path);
    ASSERT_TRUE(reader.ok());
    const ReadAll all = read_all(*reader);
    EXPECT_EQ(all.stats.corrupt_chunks, 0u);
    ASSERT_EQ(all.msgs.size(), tails.size());
    for (std::size_t i = 0; i < tails.size(); ++i) {
      EXPECT_EQ(all.msgs[i].data.size(), 33 + tails[i]);
    }
  }
}

TEST_F(mcap, ByteLayoutOfATinyUncompressedFile) {
  const fs::path path = dir_ / "tiny.mcap";
  WriterOptions opt;
  opt.compression = Compression::kNone;
  opt.profile = "x-test";
  opt.library = "lib";
  auto w = Writer::open(path, opt);
  ASSERT_TRUE(w.ok());
  ASSERT_EQ(*(*w)->add_schema("S", "omgidl", "struct S {};"), 1);
  ASSERT_EQ(*(*w)->add_channel(1, "/t", "cdr"), 0);
  const std::vector<std::byte> data = {std::byte{1}, std::byte{2}, std::byte{3}};
  MessageView v;
  v.channel_id = 0;
  v.sequence = 42;
  v.log_time = from_wire_ns(1000);
  v.publish_time = from_wire_ns(999);
  v.data = data;
  ASSERT_TRUE((*w)->write(v).ok());
  ASSERT_TRUE((*w)->close().ok());
  const Bytes b = read_bytes(path);
  const Bytes magic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  ASSERT_GT(b.size(), 100u);
  EXPECT_EQ(Bytes(b.begin(), b.begin() + 8), magic);
  EXPECT_EQ(Bytes(b.end() - 8, b.end()), magic);
  // Header: opcode 1, length 4 + 6 + 4 + 3, profile, library.
  EXPECT_EQ(b[8], 0x01);
  EXPECT_EQ(le(b, 9, 8), 17u);
  EXPECT_EQ(le(b, 17, 4), 6u);
  EXPECT_EQ(std::string(b.begin() + 21, b.begin() + 27), "x-test");
  EXPECT_EQ(std::string(b.begin() + 31, b.begin() + 34), "lib");

  const Layout layout = parse_layout(b);
  std::vector<std::uint8_t> ops;
  for (const auto& r : layout.records) ops.push_back(r.op);
  // Data: schema, channel, chunk, message index, data end; summary: schema, channel,
  // statistics, chunk index; 4 summary offsets; footer.
  EXPECT_EQ(ops, (std::vector<std::uint8_t>{0x01, 0x03, 0x04, 0x06, 0x07, 0x0F, 0x03, 0x04, 0x0B,
                                            0x08, 0x0E, 0x0E, 0x0E, 0x0E, 0x02}));
  ASSERT_EQ(layout.chunks.size(), 1u);
  const std::size_t chunk = layout.chunks[0].pos;
  EXPECT_EQ(le(b, chunk + 9, 8), 1000u);           // message_start_time
  EXPECT_EQ(le(b, chunk + 17, 8), 1000u);          // message_end_time
  EXPECT_EQ(le(b, chunk + 25, 8), 9u + 22u + 3u);  // uncompressed_size
  EXPECT_EQ(le(b, chunk + 37, 4), 0u);             // compression ""
  EXPECT_EQ(le(b, chunk + 41, 8), 34u);            // records length
  const std::size_t rec = chunk + 49;
  EXPECT_EQ(le(b, chunk + 33, 4), crc32_bitwise(&b[rec], 34));
  EXPECT_EQ(b[rec], 0x05);
  EXPECT_EQ(le(b, rec + 1, 8), 25u);
  EXPECT_EQ(le(b, rec + 9, 2), 0u);      // channel
  EXPECT_EQ(le(b, rec + 11, 4), 42u);    // sequence
  EXPECT_EQ(le(b, rec + 15, 8), 1000u);  // log time
  EXPECT_EQ(le(b, rec + 23, 8), 999u);   // publish time
  EXPECT_EQ(b[rec + 33], 3);
  // Message index: channel 0, one entry (1000, offset 0).
  const std::size_t mi = layout.chunks[0].end;
  EXPECT_EQ(b[mi], 0x07);
  EXPECT_EQ(le(b, mi + 11, 4), 16u);
  EXPECT_EQ(le(b, mi + 15, 8), 1000u);
  EXPECT_EQ(le(b, mi + 23, 8), 0u);

  const std::size_t footer = b.size() - 8 - 29;
  ASSERT_EQ(b[footer], 0x02);
  EXPECT_EQ(le(b, footer + 1, 8), 20u);
  const std::size_t summary_start = le(b, footer + 9, 8);
  const std::size_t offsets_start = le(b, footer + 17, 8);
  EXPECT_EQ(b.at(summary_start), 0x03);
  EXPECT_EQ(b.at(summary_start - 9 - 4), 0x0F);  // data end just before
  EXPECT_EQ(b.at(offsets_start), 0x0E);
  EXPECT_EQ(le(b, footer + 25, 4), crc32_bitwise(&b[summary_start], footer + 25 - summary_start));
  // Each summary offset points at a group of records with its opcode.
  for (std::size_t at = offsets_start; at < footer; at += 9 + 17) {
    ASSERT_EQ(b[at], 0x0E);
    const std::uint8_t group = b[at + 9];
    const std::size_t start = le(b, at + 10, 8);
    const std::size_t length = le(b, at + 18, 8);
    EXPECT_EQ(b.at(start), group);
    EXPECT_LE(start + length, offsets_start);
  }
  // Chunk index points back at the chunk and its message index.
  const auto ci = std::find_if(layout.records.begin(), layout.records.end(),
                               [](const auto& r) { return r.op == 0x08; });
  ASSERT_NE(ci, layout.records.end());
  EXPECT_EQ(le(b, ci->pos + 25, 8), chunk);
  EXPECT_EQ(le(b, ci->pos + 33, 8), layout.chunks[0].end - chunk);
  EXPECT_EQ(le(b, ci->pos + 41, 4), 10u);
  EXPECT_EQ(le(b, ci->pos + 47, 8), mi);
}

/// Expected result of opening `cut` bytes of a file whose full layout is `full`.
struct CutExpectation {
  bool opens = false;
  std::size_t chunks = 0;
  std::size_t messages = 0;
  std::size_t skipped = 0;
};

CutExpectation expect_cut(const Layout& full, std::size_t cut) {
  CutExpectation e;
  const std::size_t header_end = full.records.at(0).end;
  e.opens = cut >= header_end;
  std::size_t last_end = header_end;
  bool data_ended = false;
  for (const auto& r : full.records) {
    if (r.end > cut) break;
    last_end = r.end;
    data_ended = data_ended || r.op == 0x0F;
  }
  for (const auto& c : full.chunks) {
    if (c.end > cut) break;
    ++e.chunks;
    e.messages += c.messages;
  }
  (void)data_ended;
  e.skipped = cut - last_end;
  return e;
}

TEST_F(mcap, EveryTruncationReadsTheCompleteChunks) {
  for (const Compression compression : {Compression::kZstd, Compression::kNone}) {
    const fs::path path = dir_ / "full.mcap";
    const auto msgs = make_messages(120);
    WriterOptions opt;
    opt.compression = compression;
    opt.chunk_size = 1024;
    const WriterStats ws = write_file(path, opt, msgs);
    const Bytes full = read_bytes(path);
    const Layout layout = parse_layout(full);
    ASSERT_EQ(layout.chunks.size(), ws.chunks);
    ASSERT_GT(layout.chunks.size(), 10u);
    auto whole = Reader::open(path);
    ASSERT_TRUE(whole.ok());
    // Longest cut first: each shorter one is a truncate() of the same file.
    const fs::path cut_path = dir_ / "cut.mcap";
    write_bytes(cut_path, full.data(), full.size());
    // Every cut near a record boundary (or in the header), every 7th byte elsewhere.
    std::vector<bool> near(full.size() + 1, false);
    for (const auto& r : layout.records) {
      for (std::size_t k = (r.pos > 40 ? r.pos - 40 : 0); k <= r.pos + 40 && k < near.size(); ++k) {
        near[k] = true;
      }
    }
    std::size_t tested = 0;
    for (std::size_t cut = full.size() - 1; cut != static_cast<std::size_t>(-1); --cut) {
      if (!near[cut] && cut % 7 != 0) continue;
      ++tested;
      SCOPED_TRACE("cut at " + std::to_string(cut) + " of " + std::to_string(full.size()));
      ASSERT_EQ(::truncate(cut_path.c_str(), static_cast<off_t>(cut)), 0);
      const CutExpectation e = expect_cut(layout, cut);
      auto reader = Reader::open(cut_path);
      ASSERT_EQ(reader.ok(), e.opens);
      if (!reader.ok()) {
        EXPECT_NE(reader.error().message.find(cut_path.string()), std::string::npos);
        continue;
      }
      const FileInfo& info = reader->info();
      ASSERT_TRUE(info.truncated);
      ASSERT_FALSE(info.has_summary);
      ASSERT_EQ(info.chunks, e.chunks);
      ASSERT_EQ(info.messages, e.messages);
      ASSERT_EQ(info.skipped_bytes, e.skipped);
      const ReadAll got = read_all(*reader);
      ASSERT_TRUE(got.ok);
      ASSERT_EQ(got.stats.corrupt_chunks, 0u);
      ASSERT_EQ(got.msgs.size(), e.messages);
      ASSERT_TRUE(std::equal(got.msgs.begin(), got.msgs.end(), msgs.begin()));
      if (e.chunks == layout.chunks.size()) {
        // The scan of a file missing only its tail agrees with the summary.
        for (const auto& [id, ci] : whole->info().channels) {
          ASSERT_EQ(info.channels.at(id).messages, ci.messages);
          ASSERT_EQ(info.channels.at(id).first_log_time, ci.first_log_time);
          ASSERT_EQ(info.channels.at(id).last_log_time, ci.last_log_time);
        }
        ASSERT_EQ(info.start, whole->info().start);
        ASSERT_EQ(info.end, whole->info().end);
        ASSERT_EQ(info.compressed_bytes, whole->info().compressed_bytes);
        ASSERT_EQ(info.compressions, whole->info().compressions);
      }
    }
    EXPECT_GT(tested, full.size() / 3);
  }
}

/// Flips one byte in the middle of chunk `index`'s records field.
void damage_chunk(Bytes& b, const Layout& layout, std::size_t index) {
  const auto& c = layout.chunks.at(index);
  const std::size_t records = c.pos + 49 + le(b, c.pos + 37, 4);
  b.at(records + (c.end - records) / 2) ^= 0x5A;
}

TEST_F(mcap, CrcMismatchSkipsOnlyThatChunk) {
  for (const Compression compression : {Compression::kNone, Compression::kZstd}) {
    const fs::path path = dir_ / "crc.mcap";
    const auto msgs = make_messages(300);
    WriterOptions opt;
    opt.compression = compression;
    opt.chunk_size = 2048;
    write_file(path, opt, msgs);
    Bytes b = read_bytes(path);
    const Layout layout = parse_layout(b);
    ASSERT_GT(layout.chunks.size(), 5u);
    damage_chunk(b, layout, 2);
    write_bytes(path, b.data(), b.size());
    std::size_t before = 0;
    for (std::size_t i = 0; i < 2; ++i) before += layout.chunks[i].messages;
    const std::size_t lost = layout.chunks[2].messages;
    std::vector<Msg> expected(msgs.begin(), msgs.begin() + static_cast<std::ptrdiff_t>(before));
    expected.insert(expected.end(), msgs.begin() + static_cast<std::ptrdiff_t>(before + lost),
                    msgs.end());

    auto reader = Reader::open(path);
    ASSERT_TRUE(reader.ok());
    const ReadAll got = read_all(*reader);
    ASSERT_TRUE(got.ok);
    EXPECT_EQ(got.stats.corrupt_chunks, 1u);
    EXPECT_EQ(got.msgs, expected);
  }
}

TEST_F(mcap, ChunkIndexesSkipChunksOfOtherChannelsUnread) {
  const fs::path path = dir_ / "skip.mcap";
  WriterOptions opt;
  opt.compression = Compression::kNone;
  opt.chunk_size = 1 << 20;
  auto w = Writer::open(path, opt);
  ASSERT_TRUE(w.ok());
  ASSERT_EQ(*(*w)->add_channel(0, "/a", "raw"), 0);
  ASSERT_EQ(*(*w)->add_channel(0, "/b", "raw"), 1);
  const std::vector<std::byte> data(64, std::byte{7});
  for (std::uint16_t ch = 0; ch < 2; ++ch) {
    for (std::uint32_t i = 0; i < 30; ++i) {
      MessageView v;
      v.channel_id = ch;
      v.sequence = i;
      v.log_time = from_wire_ns(1000u * (ch * 30u + i));
      v.data = data;
      ASSERT_TRUE((*w)->write(v).ok());
      if (i % 10 == 9) {
        ASSERT_TRUE((*w)->flush().ok());
      }
    }
  }
  ASSERT_TRUE((*w)->close().ok());
  Bytes b = read_bytes(path);
  const Layout layout = parse_layout(b);
  ASSERT_EQ(layout.chunks.size(), 6u);
  damage_chunk(b, layout, 1);  // /a, times 10000..19000
  write_bytes(path, b.data(), b.size());
  auto reader = Reader::open(path);
  ASSERT_TRUE(reader.ok());
  ASSERT_TRUE(reader->info().has_summary);

  ReadOptions only_b;
  only_b.topics = {"/b"};
  const ReadAll b_msgs = read_all(*reader, only_b);
  EXPECT_EQ(b_msgs.msgs.size(), 30u);
  EXPECT_EQ(b_msgs.stats.corrupt_chunks, 0u);  // the damaged chunk was not read

  ReadOptions later;
  later.start = from_wire_ns(20000);
  const ReadAll later_msgs = read_all(*reader, later);
  EXPECT_EQ(later_msgs.msgs.size(), 40u);
  EXPECT_EQ(later_msgs.stats.corrupt_chunks, 0u);

  const ReadAll a_msgs = read_all(*reader, ReadOptions{{"/a"}, {}, {}});
  EXPECT_EQ(a_msgs.msgs.size(), 20u);
  EXPECT_EQ(a_msgs.stats.corrupt_chunks, 1u);
}

/// Little-endian record building for hand-made files.
struct Builder {
  Bytes b;
  void u8(std::uint8_t v) { b.push_back(v); }
  void u16(std::uint16_t v) { num(v, 2); }
  void u32(std::uint32_t v) { num(v, 4); }
  void u64(std::uint64_t v) { num(v, 8); }
  void num(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    b.insert(b.end(), s.begin(), s.end());
  }
  void raw(const Bytes& r) { b.insert(b.end(), r.begin(), r.end()); }
  void record(std::uint8_t op, const Bytes& body) {
    u8(op);
    u64(body.size());
    raw(body);
  }
};

Bytes message_body(std::uint16_t channel, std::uint64_t t, const std::string& data) {
  Builder m;
  m.u16(channel);
  m.u32(9);
  m.u64(t);
  m.u64(t);
  m.b.insert(m.b.end(), data.begin(), data.end());
  return m.b;
}

Bytes chunk_body(const std::string& compression, const Bytes& records, std::uint64_t t) {
  Builder c;
  c.u64(t);
  c.u64(t);
  c.u64(records.size());
  c.u32(0);
  c.str(compression);
  c.u64(records.size());
  c.raw(records);
  return c.b;
}

/// Header, schema 1, channel 5, a top-level message, an unknown record, an lz4 chunk, a chunk
/// defining channel 7 inside it, data end, a footer without summary.
Bytes handmade_file() {
  Builder f;
  f.raw({0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'});
  Builder h;
  h.str("");
  h.str("hand");
  f.record(0x01, h.b);
  Builder s;
  s.u16(1);
  s.str("S");
  s.str("jsonschema");
  s.str("{}");
  f.record(0x03, s.b);
  Builder c5;
  c5.u16(5);
  c5.u16(1);
  c5.str("/five");
  c5.str("json");
  c5.u32(0);
  f.record(0x04, c5.b);
  f.record(0x05, message_body(5, 100, "top-level"));
  f.record(0x80, Bytes{1, 2, 3, 4});
  f.record(0x06, chunk_body("lz4", Bytes{9, 9, 9, 9, 9}, 150));
  Builder inner;
  Builder c7;
  c7.u16(7);
  c7.u16(0);
  c7.str("/seven");
  c7.str("raw");
  c7.u32(0);
  inner.record(0x04, c7.b);
  inner.record(0x05, message_body(7, 200, "in chunk"));
  f.record(0x06, chunk_body("", inner.b, 200));
  f.record(0x0F, Bytes{0, 0, 0, 0});
  Builder footer;
  footer.u64(0);
  footer.u64(0);
  footer.u32(0);
  f.record(0x02, footer.b);
  f.raw({0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'});
  return f.b;
}

TEST_F(mcap, HandmadeFileWithoutSummary) {
  const fs::path path = dir_ / "hand.mcap";
  const Bytes bytes = handmade_file();
  write_bytes(path, bytes.data(), bytes.size());
  auto reader = Reader::open(path);
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  const FileInfo& info = reader->info();
  EXPECT_FALSE(info.truncated);
  EXPECT_FALSE(info.has_summary);
  EXPECT_EQ(info.library, "hand");
  EXPECT_EQ(info.chunks, 2u);
  EXPECT_EQ(info.compressions, (std::set<std::string>{"", "lz4"}));
  EXPECT_EQ(info.messages, 2u);
  ASSERT_EQ(info.channels.size(), 2u);
  EXPECT_EQ(info.channels.at(5).messages, 1u);
  EXPECT_EQ(info.channels.at(7).channel.topic, "/seven");
  EXPECT_EQ(info.start, from_wire_ns(100));
  EXPECT_EQ(info.end, from_wire_ns(200));

  std::vector<std::string> got;
  auto r = reader->read({}, [&](const MessageRecord& m) {
    got.push_back(m.channel->topic + ":" +
                  std::string(reinterpret_cast<const char*>(m.data.data()), m.data.size()) + ":" +
                  (m.schema ? m.schema->name : "-"));
    return true;
  });
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->corrupt_chunks, 1u);  // lz4 is not supported
  EXPECT_EQ(got, (std::vector<std::string>{"/five:top-level:S", "/seven:in chunk:-"}));

  // recover() keeps both messages and writes an indexed file.
  const fs::path out = dir_ / "hand-recovered.mcap";
  auto report = recover(path, out, {});
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_EQ(report->messages, 2u);
  auto again = Reader::open(out);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->info().has_summary);
  EXPECT_EQ(again->info().messages, 2u);
}

TEST_F(mcap, RecoverRewritesATruncatedFile) {
  const fs::path path = dir_ / "long.mcap";
  const auto msgs = make_messages(600);
  WriterOptions opt;
  opt.chunk_size = 2048;
  write_file(path, opt, msgs);
  const Bytes full = read_bytes(path);
  const Layout layout = parse_layout(full);
  ASSERT_GT(layout.chunks.size(), 8u);
  const std::size_t cut = (layout.chunks[7].pos + layout.chunks[7].end) / 2;
  const fs::path cut_path = dir_ / "cut.mcap";
  write_bytes(cut_path, full.data(), cut);
  auto cut_reader = Reader::open(cut_path);
  ASSERT_TRUE(cut_reader.ok());
  ASSERT_TRUE(cut_reader->info().truncated);
  const ReadAll before = read_all(*cut_reader);
  std::size_t expected = 0;
  for (std::size_t i = 0; i < 7; ++i) expected += layout.chunks[i].messages;
  ASSERT_EQ(before.msgs.size(), expected);

  const fs::path out = dir_ / "recovered.mcap";
  auto report = recover(cut_path, out, opt);
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_TRUE(report->input_truncated);
  EXPECT_EQ(report->messages, expected);
  EXPECT_EQ(report->skipped_bytes, cut - layout.chunks[7].pos);
  auto reader = Reader::open(out);
  ASSERT_TRUE(reader.ok());
  const FileInfo& info = reader->info();
  EXPECT_TRUE(info.has_summary);
  EXPECT_FALSE(info.truncated);
  EXPECT_EQ(info.messages, expected);
  EXPECT_EQ(info.schemas.size(), 2u);
  for (std::uint16_t c = 0; c < 3; ++c) EXPECT_EQ(info.channels.at(c).channel.topic, kTopics[c]);
  EXPECT_EQ(info.channels.at(1).channel.schema_id, 2);
  EXPECT_EQ(read_all(*reader).msgs, before.msgs);
}

TEST_F(mcap, SigkilledWriterLeavesItsFlushedChunks) {
  const fs::path path = dir_ / "killed.mcap";
  const auto msgs = make_messages(400);
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    WriterOptions opt;
    opt.chunk_size = 1500;
    auto w = Writer::open(path, opt);
    if (!w.ok()) ::_exit(2);
    for (const auto& topic : kTopics) (void)(*w)->add_channel(0, topic, "raw");
    std::uint64_t chunks = 0;
    for (std::size_t i = 0; i < msgs.size(); ++i) {
      MessageView v;
      v.channel_id = msgs[i].channel;
      v.sequence = msgs[i].sequence;
      v.log_time = from_wire_ns(msgs[i].log);
      v.publish_time = from_wire_ns(msgs[i].publish);
      v.data = msgs[i].data;
      if (!(*w)->write(v).ok()) ::_exit(3);
      if (i % 25 == 24 && !(*w)->flush().ok()) ::_exit(4);
      if ((*w)->stats().chunks != chunks && i % 25 == 24) {
        chunks = (*w)->stats().chunks;
        const std::uint64_t report[2] = {chunks, i + 1};  // messages flushed so far
        if (::write(fds[1], report, sizeof report) != sizeof report) ::_exit(5);
      }
      if (i == 260) ::raise(SIGKILL);
    }
    ::_exit(6);
  }
  ::close(fds[1]);
  std::uint64_t last[2] = {0, 0};
  std::uint64_t report[2];
  while (::read(fds[0], report, sizeof report) == sizeof report)
    std::memcpy(last, report, sizeof last);
  ::close(fds[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status)) << "child exit " << WEXITSTATUS(status);
  ASSERT_EQ(WTERMSIG(status), SIGKILL);
  ASSERT_EQ(last[1], 250u);

  auto reader = Reader::open(path);
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  EXPECT_TRUE(reader->info().truncated);
  EXPECT_GE(reader->info().chunks, last[0]);
  const ReadAll got = read_all(*reader);
  ASSERT_TRUE(got.ok);
  EXPECT_GE(got.msgs.size(), last[1]);
  EXPECT_LE(got.msgs.size(), 261u);
  EXPECT_TRUE(std::equal(got.msgs.begin(), got.msgs.end(), msgs.begin()));
  EXPECT_EQ(reader->info().messages, got.msgs.size());
}

TEST_F(mcap, ErrorsNameTheFile) {
  const fs::path missing = dir_ / "missing.mcap";
  auto r1 = Reader::open(missing);
  ASSERT_FALSE(r1.ok());
  EXPECT_NE(r1.error().message.find(missing.string()), std::string::npos);

  const fs::path empty = dir_ / "empty.mcap";
  write_bytes(empty, nullptr, 0);
  auto r2 = Reader::open(empty);
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.error().message.find(empty.string()), std::string::npos);
  EXPECT_NE(r2.error().message.find("empty"), std::string::npos);

  const fs::path bad = dir_ / "bad.mcap";
  const std::string text = "this is not an mcap file at all";
  write_bytes(bad, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  auto r3 = Reader::open(bad);
  ASSERT_FALSE(r3.ok());
  EXPECT_NE(r3.error().message.find(bad.string()), std::string::npos);
  EXPECT_NE(r3.error().message.find("magic"), std::string::npos);

  const fs::path nodir = dir_ / "no" / "such" / "dir.mcap";
  auto w1 = Writer::open(nodir, {});
  ASSERT_FALSE(w1.ok());
  EXPECT_NE(w1.error().message.find(nodir.string()), std::string::npos);

  auto w = Writer::open(dir_ / "w.mcap", {});
  ASSERT_TRUE(w.ok());
  EXPECT_FALSE((*w)->add_channel(3, "/x", "cdr").ok());  // no schema 3
  MessageView v;
  v.channel_id = 0;
  const Status s = (*w)->write(v);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("w.mcap"), std::string::npos);
  EXPECT_TRUE((*w)->close().ok());
  EXPECT_TRUE((*w)->close().ok());  // idempotent
  EXPECT_FALSE((*w)->write(v).ok());

  EXPECT_EQ(*parse_compression("none"), Compression::kNone);
  EXPECT_EQ(*parse_compression("zstd"), Compression::kZstd);
  auto lz4 = parse_compression("lz4");
  ASSERT_FALSE(lz4.ok());
  EXPECT_NE(lz4.error().message.find("lz4"), std::string::npos);
  EXPECT_EQ(compression_name(Compression::kNone), "");
  EXPECT_EQ(compression_name(Compression::kZstd), "zstd");
}

TEST_F(mcap, EmptyWriterFileIsValid) {
  const fs::path path = dir_ / "nothing.mcap";
  {
    auto w = Writer::open(path, {});
    ASSERT_TRUE(w.ok());
  }  // the destructor closes it
  auto reader = Reader::open(path);
  ASSERT_TRUE(reader.ok());
  EXPECT_TRUE(reader->info().has_summary);
  EXPECT_EQ(reader->info().messages, 0u);
  EXPECT_EQ(reader->info().chunks, 0u);
  EXPECT_FALSE(reader->info().start.has_value());
  EXPECT_EQ(read_all(*reader).msgs.size(), 0u);
}

/// Writes the fuzz seeds (to $EVFUSE_MCAP_SEED_DIR when set) and checks they read back.
TEST_F(mcap, FuzzSeedsReadBack) {
  const char* env = std::getenv("EVFUSE_MCAP_SEED_DIR");
  const fs::path seeds = env != nullptr ? fs::path(env) : dir_ / "seeds";
  fs::create_directories(seeds);
  const auto msgs = make_messages(12);
  WriterOptions opt;
  opt.chunk_size = 600;
  write_file(seeds / "zstd.mcap", opt, msgs);
  opt.compression = Compression::kNone;
  write_file(seeds / "none.mcap", opt, msgs);
  const Bytes hand = handmade_file();
  write_bytes(seeds / "hand.mcap", hand.data(), hand.size());
  for (const char* name : {"zstd.mcap", "none.mcap"}) {
    auto reader = Reader::open(seeds / name);
    ASSERT_TRUE(reader.ok());
    EXPECT_EQ(read_all(*reader).msgs, msgs) << name;
  }
}

}  // namespace
}  // namespace evfuse::io::mcap
