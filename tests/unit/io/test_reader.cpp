// EventFileReader and inspect() on small files written by the test.

#include <gtest/gtest.h>

#include "evfuse/io/reader.hpp"
#include "io_test_util.hpp"

namespace evfuse::io {
namespace {

std::filesystem::path write_file(const std::string& name, std::string_view content) {
  const auto path = std::filesystem::path(EVFUSE_BINARY_DIR) / name;
  std::ofstream out(path, std::ios::binary);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  return path;
}

TEST(Reader, TextFileByExtension) {
  const auto path =
      write_file("test_io_reader.csv", "# geometry 10x10\nt,x,y,p\n5,1,2,1\n9,3,4,0\n12,10,1,1");
  auto s = inspect(path);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->format, Format::kText);
  EXPECT_EQ(s->width, 10);
  EXPECT_EQ(s->events, 2u);
  EXPECT_EQ(s->on, 1u);
  EXPECT_EQ(s->off, 1u);
  EXPECT_EQ(s->t_min_us, 5);
  EXPECT_EQ(s->t_max_us, 9);
  EXPECT_EQ(s->sum_t_us, 14);
  EXPECT_EQ(s->sum_x, 4u);
  EXPECT_EQ(s->sum_y, 6u);
  EXPECT_EQ(s->errors, 1u);  // x = 10 outside 10x10.
  std::filesystem::remove(path);
}

TEST(Reader, UnknownFormatAndMissingFileFail) {
  const auto path = write_file("test_io_reader_unknown.raw", "% date today\n\x01\x02");
  EventFileReader reader;
  const Status st = reader.open(path);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("format unknown"), std::string::npos);
  ASSERT_TRUE(reader.open(path, Format::kEvt3).ok());  // The override makes it readable.
  std::vector<Event> e;
  std::vector<TriggerEvent> t;
  while (!reader.eof()) ASSERT_TRUE(reader.read_next(e, t).ok());
  EXPECT_EQ(reader.stats().skipped_words, 1u);
  EXPECT_FALSE(inspect("/nonexistent/file.evt3.raw").ok());
  EventFileReader closed;
  EXPECT_FALSE(closed.read_next(e, t).ok());
  EXPECT_FALSE(closed.rewind().ok());
  std::filesystem::remove(path);
}

TEST(Reader, DatWithUnsupportedRecordSizeFails) {
  const auto path = write_file("test_io_reader.dat", std::string("% Version 2\n\x0c\x10", 14));
  EXPECT_FALSE(inspect(path).ok());
  std::filesystem::remove(path);
}

TEST(Reader, EmptyPayload) {
  const auto path = write_file("test_io_reader_empty.evt3.raw", "% evt 3.0\n% end\n");
  auto s = inspect(path);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->events, 0u);
  EXPECT_EQ(s->t_min_us, 0);
  EXPECT_EQ(s->errors, 0u);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace evfuse::io
