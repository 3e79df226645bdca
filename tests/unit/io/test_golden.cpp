// The four real recordings must reproduce every golden figure of shared/data/events/README.md,
// whatever the chunking, and survive truncation and corruption.

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <random>

#include "evfuse/io/header.hpp"
#include "evfuse/io/reader.hpp"
#include "io_test_util.hpp"

namespace evfuse::io {
namespace {

using test::Decoded;

struct Golden {
  const char* file;
  Format format;
  std::uint16_t width, height;
  std::uint64_t events, off, on;
  std::int64_t t_min, t_max, sum_t;
  std::uint64_t sum_x, sum_y, triggers;
};

// Figures from the README's "Expected decode (golden figures)" table. Geometry: from the header
// (format/geometry fields) or the sensor generation (plugin_name); the DAT file gives none.
const Golden kGolden[] = {
    {"gen41_evk3_1280x720.evt3.raw", Format::kEvt3, 1280, 720, 219596, 104064, 115532, 11718656,
     11727457, 2574324900467, 159113225, 85638051, 0},
    {"evt3_with_triggers_1280x720.raw", Format::kEvt3, 1280, 720, 82469, 41030, 41439, 14224870,
     15476187, 1222326831810, 42078718, 31656267, 2},
    {"gen3_640x480.evt2.raw", Format::kEvt2, 640, 480, 539481, 171626, 367855, 1317888, 1367888,
     724340275912, 171811022, 110162026, 0},
    {"ncars_car_sample.dat", Format::kDat, 0, 0, 2009, 659, 1350, 0, 99952, 98196680, 93457, 40463,
     0},
};

class GoldenFile : public ::testing::TestWithParam<Golden> {
 protected:
  std::filesystem::path path() const { return test::events_dir() / GetParam().file; }

  /// Header and decoder for the file held in memory.
  struct Loaded {
    std::vector<std::uint8_t> bytes;
    FileHeader header;
    std::span<const std::uint8_t> payload() const {
      return std::span<const std::uint8_t>(bytes).subspan(header.data_offset);
    }
  };
  Loaded load() const {
    Loaded l;
    l.bytes = test::read_bytes(path());
    auto h = parse_header(l.bytes, header_style(GetParam().format));
    EXPECT_TRUE(h.ok());
    l.header = h.value();
    return l;
  }
  std::unique_ptr<Decoder> decoder(const Loaded& l) const {
    return make_decoder(GetParam().format, l.header.geometry);
  }
};

TEST_P(GoldenFile, InspectMatchesEveryGoldenFigure) {
  EVFUSE_REQUIRE_FILE(path());
  const Golden& g = GetParam();
  auto r = inspect(path());
  ASSERT_TRUE(r.ok()) << r.error().message;
  const InspectSummary& s = r.value();
  EXPECT_EQ(s.format, g.format);
  EXPECT_EQ(s.width, g.width);
  EXPECT_EQ(s.height, g.height);
  EXPECT_EQ(s.events, g.events);
  EXPECT_EQ(s.off, g.off);
  EXPECT_EQ(s.on, g.on);
  EXPECT_EQ(s.t_min_us, g.t_min);
  EXPECT_EQ(s.t_max_us, g.t_max);
  EXPECT_EQ(s.sum_t_us, g.sum_t);
  EXPECT_EQ(s.sum_x, g.sum_x);
  EXPECT_EQ(s.sum_y, g.sum_y);
  EXPECT_EQ(s.triggers, g.triggers);
  EXPECT_EQ(s.errors, 0u);
}

TEST_P(GoldenFile, RandomChunkSizesGiveIdenticalResults) {
  EVFUSE_REQUIRE_FILE(path());
  const Loaded l = load();
  const Decoded whole = test::decode_all(*decoder(l), l.payload());
  ASSERT_EQ(whole.events.size(), GetParam().events);
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    const Decoded chunked = test::decode_random_chunks(*decoder(l), l.payload(), seed);
    EXPECT_EQ(chunked.events, whole.events) << "seed " << seed;
    EXPECT_EQ(chunked.triggers, whole.triggers) << "seed " << seed;
    EXPECT_EQ(chunked.stats, whole.stats) << "seed " << seed;
  }
  // Tiny chunks (1..7 bytes) over the first 64 KiB: every mid-word split.
  const auto head = l.payload().first(std::min<std::size_t>(l.payload().size(), 65536));
  const Decoded a = test::decode_all(*decoder(l), head);
  const Decoded b = test::decode_random_chunks(*decoder(l), head, 99, 7);
  EXPECT_EQ(a.events, b.events);
  EXPECT_EQ(a.stats, b.stats);
}

TEST_P(GoldenFile, ReaderWithSmallReadsMatchesAndRewinds) {
  EVFUSE_REQUIRE_FILE(path());
  EventFileReader reader;
  ASSERT_TRUE(reader.open(path()).ok());
  EXPECT_EQ(reader.format(), GetParam().format);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<Event> events;
    std::vector<TriggerEvent> triggers;
    std::size_t total = 0;
    while (!reader.eof()) {
      auto n = reader.read_next(events, triggers, 1000 + 7 * static_cast<std::size_t>(pass));
      ASSERT_TRUE(n.ok());
      total += n.value();
    }
    EXPECT_EQ(events.size(), GetParam().events);
    EXPECT_EQ(triggers.size(), GetParam().triggers);
    EXPECT_EQ(reader.stats().errors, 0u);
    EXPECT_EQ(total, reader.stats().bytes);
    ASSERT_TRUE(reader.rewind().ok());
  }
}

TEST_P(GoldenFile, TruncatedFileDecodesUpToTheDamage) {
  EVFUSE_REQUIRE_FILE(path());
  const Loaded l = load();
  const Decoded whole = test::decode_all(*decoder(l), l.payload());
  const std::size_t word = word_size(GetParam().format);
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::size_t> cut(0, l.payload().size());
  for (int i = 0; i < 20; ++i) {
    const std::size_t n = cut(rng);
    const Decoded part = test::decode_all(*decoder(l), l.payload().first(n));
    ASSERT_LE(part.events.size(), whole.events.size());
    EXPECT_TRUE(std::equal(part.events.begin(), part.events.end(), whole.events.begin()))
        << "cut at " << n;
    EXPECT_EQ(part.stats.errors, n % word != 0 ? 1u : 0u) << "cut at " << n;
  }
}

TEST_P(GoldenFile, CorruptedBytesNeverCrash) {
  EVFUSE_REQUIRE_FILE(path());
  Loaded l = load();
  std::mt19937 rng(11);
  std::vector<std::uint8_t> bad(l.payload().begin(), l.payload().end());
  std::uniform_int_distribution<std::size_t> pos(0, bad.size() - 1);
  for (int i = 0; i < 2000; ++i) bad[pos(rng)] = static_cast<std::uint8_t>(rng());
  const Decoded d = test::decode_random_chunks(*decoder(l), bad, 5);
  EXPECT_LE(d.events.size(), 32 * bad.size());
  if (GetParam().format != Format::kDat) {
    EXPECT_GT(d.stats.errors, 0u);  // Reserved word types or out-of-geometry pixels.
  }
  for (const Event& e : d.events) {
    if (l.header.geometry.width != 0) {
      ASSERT_LT(e.x, l.header.geometry.width);
      ASSERT_LT(e.y, l.header.geometry.height);
    }
  }
}

std::string golden_name(const ::testing::TestParamInfo<Golden>& param_info) {
  std::string n = param_info.param.file;
  std::replace_if(
      n.begin(), n.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) == 0; },
      '_');
  return n;
}

INSTANTIATE_TEST_SUITE_P(RealRecordings, GoldenFile, ::testing::ValuesIn(kGolden), golden_name);

TEST(GoldenTriggers, TwoEdgesWithTimeValueAndChannel) {
  const auto path = test::events_dir() / "evt3_with_triggers_1280x720.raw";
  EVFUSE_REQUIRE_FILE(path);
  EventFileReader reader;
  ASSERT_TRUE(reader.open(path).ok());
  std::vector<Event> events;
  std::vector<TriggerEvent> triggers;
  while (!reader.eof()) ASSERT_TRUE(reader.read_next(events, triggers).ok());
  ASSERT_EQ(triggers.size(), 2u);
  EXPECT_EQ(triggers[0], test::trig(14547491, 0, 0));
  EXPECT_EQ(triggers[1], test::trig(14549491, 0, 1));
}

TEST(GoldenFormats, FormatComesFromHeaderExtensionOrOverride) {
  const auto evt3 = test::events_dir() / "evt3_with_triggers_1280x720.raw";
  EVFUSE_REQUIRE_FILE(evt3);
  EventFileReader reader;
  ASSERT_TRUE(reader.open(evt3).ok());  // `% evt 3.0` / `% format EVT3;...`
  EXPECT_EQ(reader.format(), Format::kEvt3);
  EXPECT_EQ(reader.geometry(), (SensorSize{1280, 720}));
  // Override wins: decoding EVT3 words as EVT2 is garbage, but never fatal.
  auto as_evt2 = inspect(evt3, Format::kEvt2);
  ASSERT_TRUE(as_evt2.ok());
  EXPECT_EQ(as_evt2.value().format, Format::kEvt2);
  EXPECT_NE(as_evt2.value().events, 82469u);
}

}  // namespace
}  // namespace evfuse::io
