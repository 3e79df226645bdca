// Edge inputs for every decoder, and inputs found by the fuzzers (tests/fuzz) that once
// misbehaved. (No fuzzer crash so far: see tests/fuzz/README.md.)

#include <gtest/gtest.h>

#include "evfuse/io/header.hpp"
#include "io_test_util.hpp"

namespace evfuse::io {
namespace {

const Format kAll[] = {Format::kEvt2, Format::kEvt21, Format::kEvt3, Format::kDat, Format::kText};

TEST(EdgeInputs, EmptyOneByteAndAllOnesNeverCrash) {
  const std::vector<std::vector<std::uint8_t>> inputs = {
      {}, {0x80}, std::vector<std::uint8_t>(4099, 0xFF), std::vector<std::uint8_t>(4099, 0x00)};
  for (const Format f : kAll) {
    for (const auto& in : inputs) {
      auto d = make_decoder(f, SensorSize{640, 480});
      const auto out = test::decode_random_chunks(*d, in, 3, 5);
      EXPECT_EQ(out.stats.bytes, in.size());
      EXPECT_LE(out.stats.errors, in.size());
      for (const Event& e : out.events) {
        EXPECT_LT(e.x, 640);
        EXPECT_LT(e.y, 480);
      }
    }
  }
}

TEST(EdgeInputs, HeaderWithoutNewlineOrPayload) {
  for (const std::string s : {"%", "% ", "%\n", "% end", "% geometry 99999999999x1\n"}) {
    const std::vector<std::uint8_t> b(s.begin(), s.end());
    for (const auto style : {HeaderStyle::kRaw, HeaderStyle::kText}) {
      auto h = parse_header(b, style);
      ASSERT_TRUE(h.ok());
      EXPECT_LE(h->data_offset, b.size());
      EXPECT_EQ(h->geometry, SensorSize{});
    }
  }
}

}  // namespace
}  // namespace evfuse::io
