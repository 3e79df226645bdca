#include <gtest/gtest.h>

#include "evfuse/io/yolo.hpp"

namespace evfuse::io {
namespace {

TEST(Yolo, WriteParseRoundTrip) {
  const std::vector<YoloBox> boxes = {{2, 0.5, 0.25, 0.125, 0.0625}, {0, 0.000001, 1, 1, 0.5}};
  const std::string text = to_yolo_txt(boxes);
  EXPECT_EQ(text, "2 0.500000 0.250000 0.125000 0.062500\n0 0.000001 1.000000 1.000000 0.500000\n");
  auto back = parse_yolo_txt(text, 7);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(*back, boxes);
  auto empty = parse_yolo_txt("", 7);
  ASSERT_TRUE(empty);
  EXPECT_TRUE(empty->empty());
}

TEST(Yolo, ToleratesBlankLinesTabsAndCarriageReturns) {
  auto b = parse_yolo_txt("\n1\t0.5 0.5 0.1 0.1\r\n  \n", 7);
  ASSERT_TRUE(b) << b.error().message;
  ASSERT_EQ(b->size(), 1u);
  EXPECT_EQ((*b)[0].class_id, 1);
}

TEST(Yolo, ErrorsNameTheLine) {
  const std::pair<const char*, const char*> cases[] = {
      {"0 0.5 0.5 0.1\n", "x.txt:1: expected 5 fields, got 4"},
      {"0 0.5 0.5 0.1 0.1\n7 0.5 0.5 0.1 0.1\n",
       "x.txt:2: class '7': expected an integer in [0, 7)"},
      {"-1 0.5 0.5 0.1 0.1", "x.txt:1: class '-1'"},
      {"1.0 0.5 0.5 0.1 0.1", "x.txt:1: class '1.0'"},
      {"1 1.5 0.5 0.1 0.1", "x.txt:1: x_center '1.5': expected a number in [0, 1]"},
      {"1 0.5 nan 0.1 0.1", "x.txt:1: y_center 'nan'"},
      {"1 0.5 0.5 0 0.1", "x.txt:1: width and height must be > 0"},
      {"1 0.5 0.5 0.1 0.1 0.9", "x.txt:1: expected 5 fields, got 6"},
  };
  for (const auto& [text, message] : cases) {
    auto b = parse_yolo_txt(text, 7, "x.txt");
    ASSERT_FALSE(b) << text;
    EXPECT_NE(b.error().message.find(message), std::string::npos) << b.error().message;
  }
  EXPECT_FALSE(read_yolo_txt("/nonexistent/x.txt", 7));
}

}  // namespace
}  // namespace evfuse::io
