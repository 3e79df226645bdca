// recorder: deploy/config/recorder.yaml loads; file names; RecorderCore writes every pushed sample
// into MCAP files that split by size, each readable on its own, with per-channel counts.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <numeric>

#include "deployed_config.hpp"
#include "evfuse/io/mcap.hpp"
#include "recorder/params.hpp"
#include "recorder/recorder_core.hpp"

namespace evfuse::recorder {
namespace {

namespace fs = std::filesystem;
const test::DeployedConfig<Params> kFile("recorder.yaml");

struct Dir {
  fs::path path =
      fs::temp_directory_path() / ("evfuse-rec-" + std::to_string(getpid()) + "-" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  Dir() { fs::create_directories(path); }
  ~Dir() { fs::remove_all(path); }
};

TEST(RecorderParams, DeployedConfigLoads) {
  auto p = config::load<Params>(kFile.path());
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->service.name, "recorder");
  EXPECT_TRUE(p->topics.empty());
  EXPECT_EQ(p->output.path, fs::path("/var/lib/evfuse/recordings/evfuse.mcap"));
  EXPECT_TRUE(p->output.timestamped);
  EXPECT_EQ(p->output.split_bytes, 4294967296ULL);
  EXPECT_EQ(p->output.writer.compression, io::mcap::Compression::kZstd);
  EXPECT_EQ(p->output.writer.zstd_level, 1);
  EXPECT_EQ(p->output.writer.chunk_size, 4194304U);
  EXPECT_EQ(p->output.queue_bytes, 1073741824ULL);
}

TEST(RecorderParams, BadValuesNameTheKey) {
  const std::string text = kFile.text();
  EXPECT_NE(kFile.error_of(test::replace(text, "compression: zstd ", "compression: lz4 "))
                .find("key 'output.compression'"),
            std::string::npos);
  EXPECT_NE(kFile.error_of(test::replace(text, "evfuse.mcap", "evfuse.bag")).find("output.path"),
            std::string::npos);
  EXPECT_NE(kFile.error_of(test::replace(text, "split_bytes: 4294967296", "split_bytes: 1000"))
                .find("output.split_bytes"),
            std::string::npos);
  EXPECT_NE(kFile.error_of(test::replace(text, "zstd_level: 1 ", "zstd_level: 30 "))
                .find("output.zstd_level"),
            std::string::npos);
}

TEST(RecorderFiles, NamesAreThePathThenNumbered) {
  OutputParams p;
  p.path = "/r/run.mcap";
  const Timestamp t{std::chrono::seconds(1766217600)};  // 2025-12-20T08:00:00Z
  EXPECT_EQ(file_name(p, t, 0), fs::path("/r/run.mcap"));
  EXPECT_EQ(file_name(p, t, 1), fs::path("/r/run_001.mcap"));
  p.timestamped = true;
  EXPECT_EQ(file_name(p, t, 0), fs::path("/r/run_20251220T080000Z.mcap"));
  EXPECT_EQ(file_name(p, t, 12), fs::path("/r/run_20251220T080000Z_012.mcap"));
}

ChannelSpec channel(const std::string& topic, const std::string& schema) {
  ChannelSpec c;
  c.topic = topic;
  c.schema_name = schema;
  c.schema_text = "struct " + schema + " {};";
  return c;
}

std::vector<std::byte> payload(std::size_t n, int seed) {
  std::vector<std::byte> b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<std::byte>((i * 31 + seed) & 255);
  return b;
}

TEST(RecorderCore, WritesEverySampleAndSplitsBySize) {
  Dir dir;
  OutputParams p;
  p.path = dir.path / "sub" / "rec.mcap";  // the folder is created
  p.split_bytes = 1 << 20;
  p.writer.chunk_size = 256 << 10;
  p.writer.compression = io::mcap::Compression::kNone;  // the pattern would compress to nothing
  RecorderCore core(p, {channel("a", "A"), channel("b", "B")});
  const Timestamp t0{std::chrono::seconds(1000)};
  ASSERT_TRUE(core.start(t0).ok());
  for (int i = 0; i < 40; ++i) {
    Sample s;
    s.channel = static_cast<std::size_t>(i % 2);
    s.log_time = t0 + std::chrono::milliseconds(i);
    s.publish_time = s.log_time - std::chrono::microseconds(300);
    s.sequence = static_cast<std::uint32_t>(i / 2);
    s.bytes = payload(100000, i);
    s.zero_tail = 1000;
    while (!core.push(std::move(s))) FAIL() << "queue full at " << i;
  }
  ASSERT_TRUE(core.stop().ok());
  const RecorderStats st = core.stats();
  EXPECT_GE(st.files.size(), 3u);
  EXPECT_EQ(st.dropped, 0u);
  EXPECT_EQ(st.channels[0].written, 20u);
  EXPECT_EQ(st.channels[1].written, 20u);
  EXPECT_EQ(st.payload_bytes, 40u * 101000);
  std::uint64_t file_bytes = 0, messages = 0;
  int next = 0;
  for (const fs::path& f : st.files) {
    file_bytes += fs::file_size(f);
    auto r = io::mcap::Reader::open(f);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_TRUE(r->info().has_summary) << f;
    auto n = r->read({}, [&](const io::mcap::MessageRecord& m) {
      EXPECT_EQ(m.channel->topic, next % 2 == 0 ? "a" : "b");
      EXPECT_EQ(m.schema->name, next % 2 == 0 ? "A" : "B");
      EXPECT_EQ(m.log_time, t0 + std::chrono::milliseconds(next));
      EXPECT_EQ(m.sequence, static_cast<std::uint32_t>(next / 2));
      const auto want = payload(100000, next);
      EXPECT_EQ(m.data.size(), 101000u);
      EXPECT_TRUE(std::equal(want.begin(), want.end(), m.data.begin()));
      EXPECT_TRUE(std::all_of(m.data.begin() + 100000, m.data.end(),
                              [](std::byte x) { return x == std::byte{0}; }));
      ++next;
      return true;
    });
    ASSERT_TRUE(n.ok());
    messages += n->messages;
  }
  EXPECT_EQ(messages, 40u);
  EXPECT_EQ(st.file_bytes, file_bytes);
}

TEST(RecorderCore, SplitsByDurationAndNeverOverwrites) {
  Dir dir;
  OutputParams p;
  p.path = dir.path / "d.mcap";
  p.split_duration = std::chrono::milliseconds(10);
  std::ofstream(dir.path / "d.mcap") << "an earlier recording";  // must survive
  RecorderCore core(p, {channel("a", "A")});
  const Timestamp t0{std::chrono::seconds(5)};
  ASSERT_TRUE(core.start(t0).ok());
  for (int i = 0; i < 40; ++i) {
    Sample s;
    s.log_time = t0 + std::chrono::milliseconds(i);
    s.bytes = payload(100, i);
    ASSERT_TRUE(core.push(std::move(s)));
  }
  ASSERT_TRUE(core.stop().ok());
  const RecorderStats st = core.stats();
  ASSERT_EQ(st.files.size(), 4u);  // 0-9, 10-19, 20-29, 30-39 ms
  EXPECT_EQ(st.files.front(), dir.path / "d_001.mcap");
  EXPECT_EQ(st.files.back(), dir.path / "d_004.mcap");
  std::ifstream old(dir.path / "d.mcap");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(old), {}), "an earlier recording");
  for (const fs::path& f : st.files) {
    auto r = io::mcap::Reader::open(f);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->info().messages, 10u) << f;
  }
}

TEST(RecorderCore, AnUnwritableFolderIsAnErrorNamingIt) {
  OutputParams p;
  p.path = "/proc/evfuse-no/rec.mcap";
  RecorderCore core(p, {channel("a", "A")});
  const Status s = core.start(Timestamp{});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("/proc/evfuse-no"), std::string::npos) << s.error().message;
  Sample x;
  x.bytes = payload(10, 0);
  EXPECT_FALSE(core.push(std::move(x)));
  EXPECT_EQ(core.stats().channels[0].dropped_write, 1u);
}

TEST(RecorderCore, SourceDropsAreCountedPerChannelInTheHealthDetail) {
  Dir dir;
  OutputParams p;
  p.path = dir.path / "d.mcap";
  RecorderCore core(p, {channel("evfuse/rgb/image", "A"), channel("evfuse/health", "B")});
  ASSERT_TRUE(core.start(Timestamp{}).ok());
  core.add_source_drops(0, 3);
  ASSERT_TRUE(core.stop().ok());
  EXPECT_EQ(core.stats().dropped, 3u);
  const std::string d = core.health_detail();
  EXPECT_NE(d.find("dropped=3"), std::string::npos) << d;
  EXPECT_NE(d.find("rgb/image=3"), std::string::npos) << d;
  EXPECT_EQ(d.find("health="), std::string::npos) << d;
}

}  // namespace
}  // namespace evfuse::recorder
