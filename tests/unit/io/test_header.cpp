// Header parsing and format detection.

#include <gtest/gtest.h>

#include "evfuse/io/header.hpp"
#include "io_test_util.hpp"

namespace evfuse::io {
namespace {

std::vector<std::uint8_t> bytes_of(std::string_view s) { return {s.begin(), s.end()}; }

TEST(Header, RawFieldsEndLineAndBinaryOffset) {
  const auto b = bytes_of(
      "% evt 3.0\n% format EVT3;height=720;width=1280\n% geometry 640x480\n% end\n% x\x01\x02");
  auto h = parse_header(b, HeaderStyle::kRaw);
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->format, Format::kEvt3);
  EXPECT_EQ(h->geometry, (SensorSize{1280, 720}));  // `format` wins over `geometry`.
  EXPECT_EQ(h->data_offset, b.size() - 5);          // After "% end\n", even if "% " follows.
  EXPECT_EQ(h->fields.size(), 3u);
  EXPECT_EQ(h->field("GEOMETRY"), "640x480");
  EXPECT_EQ(h->field("missing"), "");
}

TEST(Header, RawWithoutEndStopsAtFirstNonHeaderLine) {
  const auto b = bytes_of("% Date 2020-09-14 09:03:25\r\n% evt 2.0\n%not a header\n");
  auto h = parse_header(b, HeaderStyle::kRaw);
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->format, Format::kEvt2);
  EXPECT_EQ(h->field("Date"), "2020-09-14 09:03:25");
  EXPECT_EQ(h->data_offset, std::string_view("% Date 2020-09-14 09:03:25\r\n% evt 2.0\n").size());
}

TEST(Header, GeometryFromFieldsOrGeneration) {
  auto g = [](std::string_view s) {
    auto b = bytes_of(s);
    return parse_header(b, HeaderStyle::kRaw).value().geometry;
  };
  EXPECT_EQ(g("% geometry 1280x720\n"), (SensorSize{1280, 720}));
  EXPECT_EQ(g("% Width 304\n% Height 240\n"), (SensorSize{304, 240}));
  EXPECT_EQ(g("% plugin_name hal_plugin_gen41_evk3\n"), (SensorSize{1280, 720}));
  EXPECT_EQ(g("% plugin_name hal_plugin_gen3_fx3\n"), (SensorSize{640, 480}));
  EXPECT_EQ(g("% sensor_generation 4.1\n"), (SensorSize{1280, 720}));
  EXPECT_EQ(g("% plugin_name hal_plugin_gen3_atis\n"), (SensorSize{480, 360}));
  EXPECT_EQ(g("% sensor_name GenX320\n"), (SensorSize{320, 320}));
  EXPECT_EQ(g("% geometry 0x720\n% plugin_name unknown\n"), (SensorSize{}));
  EXPECT_EQ(g("% format EVT21;width=1280\n% geometry 640x480\n"), (SensorSize{640, 480}));
}

TEST(Header, UnusableFieldsAreNamedNotDropped) {
  auto problems = [](std::string_view s) {
    auto b = bytes_of(s);
    return parse_header(b, HeaderStyle::kRaw).value().problems;
  };
  EXPECT_EQ(problems("% evt 9.9\n"),
            std::vector<std::string>{"'evt 9.9': unknown event format (expected 2.0, 2.1 or 3.0)"});
  EXPECT_EQ(problems("% geometry 99999x99999\n"),
            std::vector<std::string>{
                "'geometry 99999x99999': not a sensor size (WxH, 1..65535 px per side)"});
  EXPECT_EQ(problems("% Width 0\n"),
            std::vector<std::string>{"'Width 0': not a sensor dimension (1..65535 px)"});
  EXPECT_TRUE(problems("% evt 3.0\n% geometry 1280x720\n").empty());
}

TEST(Header, FormatNames) {
  auto f = [](std::string_view s) {
    auto b = bytes_of(s);
    return parse_header(b, HeaderStyle::kRaw).value().format;
  };
  EXPECT_EQ(f("% evt 2.1\n"), Format::kEvt21);
  EXPECT_EQ(f("% format EVT21;height=720;width=1280\n"), Format::kEvt21);
  EXPECT_EQ(f("% format EVT2\n"), Format::kEvt2);
  EXPECT_EQ(f("% evt 4.0\n"), Format::kUnknown);
  EXPECT_EQ(f(""), Format::kUnknown);
}

TEST(Header, DatTypeAndSizeBytes) {
  auto b = bytes_of("% Data file containing Event2D events.\n% Version 2\n% Width 304\n");
  b.push_back(0x00);
  b.push_back(0x08);
  b.push_back(0xAA);
  auto h = parse_header(b, HeaderStyle::kDat);
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->format, Format::kDat);
  EXPECT_EQ(h->dat_event_type, 0);
  EXPECT_EQ(h->dat_event_size, 8);
  EXPECT_EQ(h->data_offset, b.size() - 1);
  EXPECT_EQ(h->geometry, SensorSize{});  // Width without Height.
  b.resize(b.size() - 2);
  EXPECT_FALSE(parse_header(b, HeaderStyle::kDat).ok());
  EXPECT_FALSE(parse_header({}, HeaderStyle::kDat).ok());
}

TEST(Header, TextLeadingComments) {
  const auto b = bytes_of("# geometry 346x260\n# note\n1 2 3 1\n# later\n");
  auto h = parse_header(b, HeaderStyle::kText);
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->format, Format::kText);
  EXPECT_EQ(h->geometry, (SensorSize{346, 260}));
  EXPECT_EQ(h->data_offset, std::string_view("# geometry 346x260\n# note\n").size());
}

TEST(Header, HeaderOnlyAndEmptyInputs) {
  const auto b = bytes_of("% evt 3.0");
  auto h = parse_header(b, HeaderStyle::kRaw);
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->data_offset, b.size());
  auto e = parse_header({}, HeaderStyle::kRaw);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->data_offset, 0u);
}

TEST(Format, NamesAndExtensions) {
  EXPECT_EQ(parse_format("EVT3"), Format::kEvt3);
  EXPECT_EQ(parse_format("evt2.1"), Format::kEvt21);
  EXPECT_EQ(parse_format(" dat "), Format::kDat);
  EXPECT_EQ(parse_format("csv"), Format::kText);
  EXPECT_EQ(parse_format("mp4"), std::nullopt);
  EXPECT_EQ(format_from_extension("a/b/rec.evt3.raw"), Format::kEvt3);
  EXPECT_EQ(format_from_extension("rec.EVT2.raw"), Format::kEvt2);
  EXPECT_EQ(format_from_extension("rec.evt21"), Format::kEvt21);
  EXPECT_EQ(format_from_extension("x.DAT"), Format::kDat);
  EXPECT_EQ(format_from_extension("x.csv"), Format::kText);
  EXPECT_EQ(format_from_extension("x.raw"), Format::kUnknown);
  for (Format f : {Format::kEvt2, Format::kEvt21, Format::kEvt3, Format::kDat, Format::kText}) {
    EXPECT_EQ(parse_format(to_string(f)), f);
  }
  EXPECT_EQ(to_string(Format::kUnknown), "unknown");
}

}  // namespace
}  // namespace evfuse::io
