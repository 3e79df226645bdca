// Hand-built word sequences for every decoder, with the events they must give.

#include <gtest/gtest.h>

#include "evfuse/io/evt3_decoder.hpp"
#include "evfuse/io/text_decoder.hpp"
#include "io_test_util.hpp"

namespace evfuse::io {
namespace {

using test::ev;
using test::le_bytes;
using test::trig;

/// Decodes whole, then byte by byte, checks both agree and returns the first.
test::Decoded decode_both_ways(Format format, std::span<const std::uint8_t> bytes,
                               SensorSize geometry = {}) {
  auto d1 = make_decoder(format, geometry);
  auto d2 = make_decoder(format, geometry);
  const test::Decoded whole = test::decode_all(*d1, bytes);
  const test::Decoded bytewise = test::decode_chunked(*d2, bytes, [] { return std::size_t{1}; });
  EXPECT_EQ(whole.events, bytewise.events);
  EXPECT_EQ(whole.triggers, bytewise.triggers);
  EXPECT_EQ(whole.stats, bytewise.stats);
  return whole;
}

// ------------------------------------------------------------------------------------ EVT 3.0

TEST(Evt3Decoder, SingleAndVectorEventsAndTrigger) {
  const auto bytes = le_bytes<std::uint16_t>({
      0x8123,  // TIME_HIGH 0x123
      0x6456,  // TIME_LOW 0x456 -> t = 0x123456
      0x0005,  // ADDR_Y 5
      0x2807,  // ADDR_X x=7 ON
      0x3010,  // VECT_BASE_X x=16 OFF
      0x4801,  // VECT_12 bits 0, 11 -> x=16, 27
      0x5003,  // VECT_8 bits 0, 1 -> x=28, 29
      0x0009,  // ADDR_Y 9
      0x2001,  // ADDR_X x=1 OFF
      0x6457,  // TIME_LOW -> t = 0x123457
      0xA301,  // EXT_TRIGGER channel 3, value 1
      0x7ABC,  // CONTINUED_4 (ignored)
      0xEFFF,  // OTHERS (ignored)
      0xF123,  // CONTINUED_12 (ignored)
  });
  const auto d = decode_both_ways(Format::kEvt3, bytes);
  const std::int64_t t = 0x123456;
  const std::vector<Event> expected = {ev(t, 7, 5, 1),  ev(t, 16, 5, 0), ev(t, 27, 5, 0),
                                       ev(t, 28, 5, 0), ev(t, 29, 5, 0), ev(t, 1, 9, 0)};
  EXPECT_EQ(d.events, expected);
  EXPECT_EQ(d.triggers, (std::vector<TriggerEvent>{trig(t + 1, 3, 1)}));
  EXPECT_EQ(d.stats.errors, 0u);
  EXPECT_EQ(d.stats.events, 6u);
  EXPECT_EQ(d.stats.triggers, 1u);
}

TEST(Evt3Decoder, SkipsWordsBeforeFirstTimeHighWithoutErrors) {
  const auto bytes =
      le_bytes<std::uint16_t>({0x2807, 0x0003, 0x4FFF, 0x6001, 0x8002, 0x6003, 0x0004, 0x2005});
  const auto d = decode_both_ways(Format::kEvt3, bytes);
  // TIME_LOW 0x001 came before the sync point and is ignored: t = 0x002 << 12 | 0x003.
  EXPECT_EQ(d.events, (std::vector<Event>{ev(0x2003, 5, 4, 0)}));
  EXPECT_EQ(d.stats.skipped_words, 4u);
  EXPECT_EQ(d.stats.errors, 0u);
}

TEST(Evt3Decoder, TimeWrapsForwardAndSmallBackwardStepsAreKept) {
  const auto bytes = le_bytes<std::uint16_t>({
      0x8FFF, 0x6FFF, 0x0001, 0x2002,  // t = 0xFFFFFF
      0x8000, 0x6000, 0x2003,          // wrap: t = 0x1000000
      0x8001, 0x6005, 0x2004,          // t = 0x1001005
      0x6004, 0x2005,                  // TIME_LOW backward step, taken as given
      0x8000, 0x2006,                  // TIME_HIGH backward by 1: as given, no wrap
  });
  const auto d = decode_both_ways(Format::kEvt3, bytes);
  const std::vector<Event> expected = {ev(0xFFFFFF, 2, 1, 0), ev(0x1000000, 3, 1, 0),
                                       ev(0x1001005, 4, 1, 0), ev(0x1001004, 5, 1, 0),
                                       ev(0x1000004, 6, 1, 0)};
  EXPECT_EQ(d.events, expected);
  EXPECT_EQ(d.stats.time_wraps, 1u);
}

TEST(Evt3Decoder, ReservedTypesAndOutOfGeometryAreErrors) {
  const auto bytes = le_bytes<std::uint16_t>({
      0x8000, 0x1000, 0x9000, 0xB000, 0xC000, 0xD000,  // 5 reserved types
      0x0002, 0x2010,                                  // x=16 >= width 16: dropped
      0x200F,                                          // x=15 ok
      0x0010, 0x2001,                                  // y=16 >= height 8: dropped
      0x0001, 0x300A, 0x4FFF,                          // x=10..21: 6 in range, 6 dropped
  });
  const auto d = decode_both_ways(Format::kEvt3, bytes, SensorSize{16, 8});
  EXPECT_EQ(d.stats.out_of_bounds, 8u);
  EXPECT_EQ(d.stats.errors, 13u);
  ASSERT_EQ(d.events.size(), 7u);
  EXPECT_EQ(d.events[0], ev(0, 15, 2, 0));
  EXPECT_EQ(d.events[1], ev(0, 10, 1, 0));
  EXPECT_EQ(d.events[6], ev(0, 15, 1, 0));
}

TEST(Evt3Decoder, TruncatedWordIsOneErrorAndResetStartsOver) {
  auto bytes = le_bytes<std::uint16_t>({0x8001, 0x0001, 0x2001});
  bytes.push_back(0x20);
  Evt3Decoder dec;
  const auto d = test::decode_all(dec, bytes);
  EXPECT_EQ(d.events.size(), 1u);
  EXPECT_EQ(d.stats.errors, 1u);
  dec.reset();
  EXPECT_EQ(dec.stats(), DecodeStats{});
  const auto again = test::decode_all(dec, std::span(bytes).first(6));
  EXPECT_EQ(again.events, d.events);
  EXPECT_EQ(again.stats.errors, 0u);
}

// ------------------------------------------------------------------------------------ EVT 2.0

std::uint32_t evt2_cd(bool on, std::uint32_t ts6, std::uint32_t x, std::uint32_t y) {
  return (on ? 1u : 0u) << 28 | ts6 << 22 | x << 11 | y;
}

TEST(Evt2Decoder, CdEventsTimeHighAndTrigger) {
  const auto bytes = le_bytes<std::uint32_t>({
      evt2_cd(true, 1, 2, 3),                 // before TIME_HIGH: skipped
      0x80000010u,                            // TIME_HIGH 0x10 -> base 0x400
      evt2_cd(true, 5, 639, 479),             // t = 0x405
      evt2_cd(false, 63, 0, 0),               // t = 0x43F
      0xA0000000u | 7u << 22 | 2u << 8 | 1u,  // trigger ch 2 value 1 at t = 0x407
      0xE0000000u, 0xF0000000u,               // OTHERS, CONTINUED: ignored
      0x20000000u, 0x90000000u,               // reserved: errors
      evt2_cd(false, 0, 640, 0),              // x out of 640x480: dropped
  });
  const auto d = decode_both_ways(Format::kEvt2, bytes, SensorSize{640, 480});
  EXPECT_EQ(d.events, (std::vector<Event>{ev(0x405, 639, 479, 1), ev(0x43F, 0, 0, 0)}));
  EXPECT_EQ(d.triggers, (std::vector<TriggerEvent>{trig(0x407, 2, 1)}));
  EXPECT_EQ(d.stats.skipped_words, 1u);
  EXPECT_EQ(d.stats.errors, 3u);
  EXPECT_EQ(d.stats.out_of_bounds, 1u);
}

TEST(Evt2Decoder, TimeHighWrapsAt34Bits) {
  const auto bytes = le_bytes<std::uint32_t>(
      {0x8FFFFFFFu, evt2_cd(true, 63, 1, 1), 0x80000000u, evt2_cd(true, 0, 1, 1)});
  const auto d = decode_both_ways(Format::kEvt2, bytes);
  const std::int64_t last = (std::int64_t{1} << 34) - 1;
  EXPECT_EQ(d.events, (std::vector<Event>{ev(last, 1, 1, 1), ev(last + 1, 1, 1, 1)}));
  EXPECT_EQ(d.stats.time_wraps, 1u);
}

// ------------------------------------------------------------------------------------ EVT 2.1

std::uint64_t evt21(std::uint64_t type, std::uint64_t ts6, std::uint64_t x, std::uint64_t y,
                    std::uint64_t valid) {
  return type << 60 | ts6 << 54 | x << 43 | y << 32 | valid;
}

TEST(Evt21Decoder, VectorisedWordsAndTrigger) {
  const auto bytes = le_bytes<std::uint64_t>({
      0x8000000200000000ull,                                         // TIME_HIGH 2 -> base 128
      evt21(1, 3, 64, 10, 0x80000005ull),                            // ON, x = 64, 66, 95, t = 131
      evt21(0, 4, 32, 11, 0x1ull),                                   // OFF x = 32, t = 132
      0xA000000000000000ull | 9ull << 54 | 1ull << 40 | 1ull << 32,  // trigger ch 1 value 1
      0xE000000000000000ull,                                         // OTHERS
      0x3000000000000000ull,                                         // reserved
  });
  const auto d = decode_both_ways(Format::kEvt21, bytes);
  const std::vector<Event> expected = {ev(131, 64, 10, 1), ev(131, 66, 10, 1), ev(131, 95, 10, 1),
                                       ev(132, 32, 11, 0)};
  EXPECT_EQ(d.events, expected);
  EXPECT_EQ(d.triggers, (std::vector<TriggerEvent>{trig(137, 1, 1)}));
  EXPECT_EQ(d.stats.errors, 1u);
}

TEST(Evt21Decoder, VectorPixelsBeyondGeometryAreDropped) {
  const auto bytes =
      le_bytes<std::uint64_t>({0x8000000000000000ull, evt21(1, 0, 320, 0, 0xFFFFFFFFull)});
  const auto d = decode_both_ways(Format::kEvt21, bytes, SensorSize{340, 10});
  EXPECT_EQ(d.events.size(), 20u);
  EXPECT_EQ(d.stats.out_of_bounds, 12u);
}

// ---------------------------------------------------------------------------------------- DAT

std::vector<std::uint8_t> dat_records(
    std::initializer_list<std::pair<std::uint32_t, std::uint32_t>> r) {
  std::vector<std::uint8_t> out;
  for (const auto& [t, packed] : r) {
    for (const std::uint32_t w : {t, packed}) {
      for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(w >> (8 * i)));
    }
  }
  return out;
}

TEST(DatDecoder, PackedRecordsAndWrap) {
  const auto bytes = dat_records({
      {100, 3u | 4u << 14 | 1u << 28},
      {0xFFFFFFF0u, 16383u | 16383u << 14},
      {5, 1u | 2u << 14},  // 32-bit wrap
      {6, 400u},           // x >= 304: dropped
  });
  const auto d = decode_both_ways(Format::kDat, bytes, SensorSize{304, 240});
  const std::vector<Event> expected = {ev(100, 3, 4, 1), ev((std::int64_t{1} << 32) + 5, 1, 2, 0)};
  EXPECT_EQ(d.events, expected);
  EXPECT_EQ(d.stats.out_of_bounds, 2u);
  EXPECT_EQ(d.stats.time_wraps, 1u);
}

// --------------------------------------------------------------------------------------- text

std::vector<std::uint8_t> text(std::string_view s) { return {s.begin(), s.end()}; }

TEST(TextDecoder, LinesCommentsSeparatorsAndErrors) {
  const auto bytes = text(
      "t,x,y,p\n"  // column header: skipped
      "# a comment\n"
      "10 1 2 1\n"
      "11,3,4,0\r\n"
      "  12\t5 , 6 -1 \n"
      "\n"
      "13 1 2\n"        // too few fields
      "14 1 2 1 9\n"    // too many
      "15 a 2 1\n"      // not a number
      "16 1 2 2\n"      // bad polarity
      "x 1 2 1\n"       // not at the start: an error, not a header
      "17 70000 1 1\n"  // beyond 16 bits: out of range
      "18 7 8 1");      // last line without '\n'
  const auto d = decode_both_ways(Format::kText, bytes);
  const std::vector<Event> expected = {ev(10, 1, 2, 1), ev(11, 3, 4, 0), ev(12, 5, 6, 0),
                                       ev(18, 7, 8, 1)};
  EXPECT_EQ(d.events, expected);
  EXPECT_EQ(d.stats.skipped_words, 1u);
  EXPECT_EQ(d.stats.errors, 6u);
  EXPECT_EQ(d.stats.events, 4u);
}

TEST(TextDecoder, OverlongLineIsOneErrorAndGeometryApplies) {
  std::string s(3 * TextDecoder::kMaxLine, '1');
  s += "\n1 2 3 1\n5 100 3 0\n";
  const auto d = decode_both_ways(Format::kText, text(s), SensorSize{10, 10});
  EXPECT_EQ(d.events, (std::vector<Event>{ev(1, 2, 3, 1)}));
  EXPECT_EQ(d.stats.errors, 2u);
  EXPECT_EQ(d.stats.out_of_bounds, 1u);
}

TEST(MakeDecoder, OneDecoderPerFormat) {
  for (Format f : {Format::kEvt2, Format::kEvt21, Format::kEvt3, Format::kDat, Format::kText}) {
    auto d = make_decoder(f, SensorSize{4, 4});
    ASSERT_NE(d, nullptr);
    EXPECT_EQ(d->format(), f);
    EXPECT_EQ(d->geometry(), (SensorSize{4, 4}));
  }
  EXPECT_EQ(make_decoder(Format::kUnknown), nullptr);
}

}  // namespace
}  // namespace evfuse::io
