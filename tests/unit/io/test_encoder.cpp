// EVT 3.0 encoder: decode(encode(x)) == x exactly.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "evfuse/io/evt3_decoder.hpp"
#include "evfuse/io/evt3_encoder.hpp"
#include "evfuse/io/header.hpp"
#include "evfuse/io/reader.hpp"
#include "io_test_util.hpp"

namespace evfuse::io {
namespace {

using test::ev;
using test::trig;

constexpr std::int64_t kWrap = std::int64_t{1} << 24;

/// Random camera-like stream: time-ordered, with bursts of adjacent same-row pixels.
std::vector<Event> random_events(std::uint32_t seed, std::size_t n, std::int64_t t0,
                                 std::int64_t max_dt) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> coin(0, 3);
  std::uniform_int_distribution<std::int64_t> dt(0, max_dt);
  std::uniform_int_distribution<int> x(0, 1279);
  std::uniform_int_distribution<int> y(0, 719);
  std::uniform_int_distribution<int> run(1, 40);
  std::uniform_int_distribution<int> gap(1, 3);
  std::vector<Event> out;
  std::int64_t t = t0;
  while (out.size() < n) {
    if (coin(rng) != 0) t += dt(rng);
    const int p = coin(rng) & 1;
    const int row = y(rng);
    int col = x(rng);
    const int len = coin(rng) == 0 ? 1 : run(rng);
    for (int k = 0; k < len && col < 1280 && out.size() < n; ++k, col += gap(rng)) {
      out.push_back(ev(t, static_cast<std::uint16_t>(col), static_cast<std::uint16_t>(row), p));
    }
  }
  return out;
}

std::vector<TriggerEvent> random_triggers(std::uint32_t seed, const std::vector<Event>& events,
                                          std::size_t n) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> at(0, events.size() - 1);
  std::vector<TriggerEvent> out;
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back(trig(events[at(rng)].t.count(), static_cast<std::uint8_t>(rng() % 16),
                       static_cast<std::uint8_t>(rng() & 1)));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  return out;
}

test::Decoded roundtrip(std::span<const Event> events, std::span<const TriggerEvent> triggers,
                        std::uint32_t chunk_seed = 0, Evt3EncodeStats* stats = nullptr) {
  Evt3Encoder encoder;
  std::vector<std::uint8_t> bytes;
  encoder.encode(events, triggers, bytes);
  if (stats != nullptr) *stats = encoder.stats();
  EXPECT_EQ(encoder.stats().words * 2, bytes.size());
  Evt3Decoder decoder;
  return chunk_seed == 0 ? test::decode_all(decoder, bytes)
                         : test::decode_random_chunks(decoder, bytes, chunk_seed);
}

TEST(Evt3Encoder, RoundTripRandomStreamsWithRandomChunks) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const auto events = random_events(seed, 50000, 1000, 3);
    const auto triggers = random_triggers(seed, events, 50);
    Evt3EncodeStats st;
    const auto d = roundtrip(events, triggers, seed, &st);
    EXPECT_EQ(d.events, events) << "seed " << seed;
    EXPECT_EQ(d.triggers, triggers) << "seed " << seed;
    EXPECT_EQ(d.stats.errors, 0u);
    EXPECT_EQ(st.dropped, 0u);
    EXPECT_GT(st.vector_words, 0u);
  }
}

TEST(Evt3Encoder, RoundTripAcrossSeveral24BitWraps) {
  // Starts 3 ms before the first wrap and spans > 3 wraps with sparse activity (gaps of ~0.7 s).
  auto events = random_events(42, 20000, kWrap - 3000, 1);
  std::int64_t shift = 0;
  for (std::size_t i = 0; i < events.size(); ++i) {
    if (i % 200 == 0) shift += 700000;
    events[i].t += Microseconds{shift};
  }
  ASSERT_GT(events.back().t.count(), 4 * kWrap);
  const auto triggers = random_triggers(43, events, 20);
  const auto d = roundtrip(events, triggers, 9);
  EXPECT_EQ(d.events, events);
  EXPECT_EQ(d.triggers, triggers);
  EXPECT_GE(d.stats.time_wraps, 4u);
}

TEST(Evt3Encoder, LongGapsAndLateStartDecodeExactly) {
  const std::vector<Event> events = {ev(3 * kWrap + 5, 1, 1, 1), ev(3 * kWrap + 5, 2, 1, 1),
                                     ev(10 * kWrap + 77, 0, 0, 0),
                                     ev(3600LL * 1000000 + 1, 1279, 719, 1)};
  const auto d = roundtrip(events, {});
  EXPECT_EQ(d.events, events);
}

TEST(Evt3Encoder, UsesVectorWordsForAdjacentPixels) {
  std::vector<Event> row;
  for (std::uint16_t x = 100; x < 200; ++x) row.push_back(ev(500, x, 7, 1));
  Evt3EncodeStats st;
  const auto d = roundtrip(row, {}, 0, &st);
  EXPECT_EQ(d.events, row);
  EXPECT_EQ(st.single_words, 0u);
  EXPECT_EQ(st.vector_words, 9u);  // 8 x VECT_12 + 1 x VECT_8 (4 pixels left).
  // TIME_HIGH, TIME_LOW, ADDR_Y, VECT_BASE_X, 9 vectors.
  EXPECT_EQ(st.words, 13u);
}

TEST(Evt3Encoder, IsolatedDuplicateAndBackwardEvents) {
  const std::vector<Event> events = {
      ev(10, 5, 5, 0),   ev(10, 5, 5, 0),   // duplicate pixel: two ADDR_X
      ev(10, 9, 5, 1),   ev(10, 30, 5, 1),  // same row, far apart: two ADDR_X
      ev(9, 3, 3, 0),                       // small backward step
      ev(5000, 4, 4, 1), ev(1, 4, 4, 1),    // back across a TIME_HIGH boundary
  };
  Evt3EncodeStats st;
  const auto d = roundtrip(events, {}, 0, &st);
  EXPECT_EQ(d.events, events);
  EXPECT_EQ(st.vector_words, 0u);
}

TEST(Evt3Encoder, DropsWhatEvt3CannotRepresent) {
  const std::vector<Event> events = {ev(-1, 1, 1, 1), ev(5, 2048, 1, 1), ev(5, 1, 2048, 1),
                                     ev(20 * kWrap, 1, 1, 1), ev(1, 1, 1, 1)};
  const std::vector<TriggerEvent> triggers = {trig(5, 16, 1), trig(5, 1, 2), trig(6, 15, 1)};
  Evt3EncodeStats st;
  const auto d = roundtrip(events, triggers, 0, &st);
  EXPECT_EQ(st.dropped, 6u);  // t<0, x, y, two bad triggers, the 20-wrap backward step.
  EXPECT_EQ(d.events, (std::vector<Event>{ev(20 * kWrap, 1, 1, 1)}));
  EXPECT_EQ(d.triggers, (std::vector<TriggerEvent>{trig(6, 15, 1)}));
}

TEST(Evt3Encoder, SuccessiveCallsContinueOneStream) {
  const auto events = random_events(3, 30000, kWrap - 50, 2);
  Evt3Encoder encoder;
  std::vector<std::uint8_t> bytes;
  for (std::size_t i = 0; i < events.size(); i += 997) {
    encoder.encode(std::span(events).subspan(i, std::min<std::size_t>(997, events.size() - i)), {},
                   bytes);
  }
  Evt3Decoder decoder;
  EXPECT_EQ(test::decode_all(decoder, bytes).events, events);
  encoder.reset();
  EXPECT_EQ(encoder.stats().words, 0u);
}

TEST(Evt3Encoder, FileWithHeaderReadsBack) {
  const auto events = random_events(8, 5000, 123456, 4);
  const auto triggers = random_triggers(8, events, 3);
  const auto bytes = encode_evt3_file(SensorSize{1280, 720}, events, triggers);
  const auto path = std::filesystem::path(EVFUSE_BINARY_DIR) / "test_io_roundtrip.raw";
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  }
  EventFileReader reader;
  ASSERT_TRUE(reader.open(path).ok());
  EXPECT_EQ(reader.format(), Format::kEvt3);
  EXPECT_EQ(reader.geometry(), (SensorSize{1280, 720}));
  std::vector<Event> got;
  std::vector<TriggerEvent> got_triggers;
  while (!reader.eof()) ASSERT_TRUE(reader.read_next(got, got_triggers, 4097).ok());
  EXPECT_EQ(got, events);
  EXPECT_EQ(got_triggers, triggers);
  std::filesystem::remove(path);
}

TEST(Evt3Encoder, HeaderWriterFields) {
  const std::pair<std::string, std::string> extra[] = {{"integrator_name", "evfuse"}};
  const std::string h = make_evt3_header(SensorSize{640, 480}, extra);
  EXPECT_EQ(h,
            "% evt 3.0\n% format EVT3;height=480;width=640\n% geometry 640x480\n"
            "% integrator_name evfuse\n% end\n");
  const std::vector<std::uint8_t> b(h.begin(), h.end());
  auto parsed = parse_header(b, HeaderStyle::kRaw);
  ASSERT_TRUE(parsed.ok());
  EXPECT_EQ(parsed->data_offset, h.size());
  EXPECT_EQ(parsed->geometry, (SensorSize{640, 480}));
}

TEST(Evt3Encoder, RealRecordingsReencodeExactly) {
  for (const char* name : {"gen41_evk3_1280x720.evt3.raw", "evt3_with_triggers_1280x720.raw",
                           "gen3_640x480.evt2.raw"}) {
    const auto path = test::events_dir() / name;
    EVFUSE_REQUIRE_FILE(path);
    EventFileReader reader;
    ASSERT_TRUE(reader.open(path).ok());
    std::vector<Event> events;
    std::vector<TriggerEvent> triggers;
    while (!reader.eof()) ASSERT_TRUE(reader.read_next(events, triggers).ok());
    Evt3EncodeStats st;
    const auto d = roundtrip(events, triggers, 17, &st);
    EXPECT_EQ(d.events, events) << name;
    EXPECT_EQ(d.triggers, triggers) << name;
    EXPECT_EQ(st.dropped, 0u) << name;
  }
}

}  // namespace
}  // namespace evfuse::io
