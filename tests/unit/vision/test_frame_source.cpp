#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "evfuse/vision/bayer.hpp"
#include "evfuse/vision/frame_source.hpp"

namespace evfuse::vision {

namespace fs = std::filesystem;

namespace {

/// Mosaic of a flat colour with the PFNC layout `pattern` (first row's first two colours).
cv::Mat mosaic(const std::string& pattern, cv::Vec3b bgr, cv::Size size) {
  auto channel = [&](char c) { return c == 'B' ? bgr[0] : c == 'G' ? bgr[1] : bgr[2]; };
  const std::string second = pattern == "RG"   ? "GB"
                             : pattern == "BG" ? "GR"
                             : pattern == "GR" ? "BG"
                                               : "RG";
  cv::Mat raw(size, CV_8UC1);
  for (int y = 0; y < size.height; ++y) {
    const std::string& row = (y % 2 == 0) ? pattern : second;
    for (int x = 0; x < size.width; ++x) raw.at<std::uint8_t>(y, x) = channel(row[x % 2]);
  }
  return raw;
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("evfuse_frames_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write_text(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

}  // namespace

TEST(Bayer, EveryPatternDemosaicsAFlatColourExactly) {
  const cv::Vec3b colour{10, 100, 200};
  for (const std::string pattern : {"RG", "GR", "GB", "BG"}) {
    const auto format = pixel_format_from_name("Bayer" + pattern + "8");
    ASSERT_TRUE(format.has_value()) << pattern;
    cv::Mat bgr;
    to_bgr(mosaic(pattern, colour, {16, 12}), *format, bgr);
    ASSERT_EQ(bgr.type(), CV_8UC3);
    for (int y = 2; y < 10; ++y) {
      for (int x = 2; x < 14; ++x) ASSERT_EQ(bgr.at<cv::Vec3b>(y, x), colour) << pattern;
    }
  }
}

TEST(Bayer, NamesRoundTripAndWrongInputTypeIsRejected) {
  for (const char* n : {"Mono8", "BayerRG8", "BayerGR8", "BayerGB8", "BayerBG8", "RGB8", "BGR8"}) {
    const auto f = pixel_format_from_name(n);
    ASSERT_TRUE(f.has_value()) << n;
    EXPECT_EQ(pixel_format_name(*f), n);
  }
  EXPECT_FALSE(pixel_format_from_name("BayerRG12").has_value());
  cv::Mat out;
  EXPECT_THROW(to_bgr(cv::Mat(4, 4, CV_8UC3), PixelFormat::kBayerRG8, out), std::invalid_argument);
  cv::Mat rgb(2, 2, CV_8UC3, cv::Scalar(1, 2, 3));
  to_bgr(rgb, PixelFormat::kRGB8, out);
  EXPECT_EQ(out.at<cv::Vec3b>(1, 1), cv::Vec3b(3, 2, 1));
}

TEST(FrameStamps, StrictCsvErrorsNameFileAndLine) {
  const fs::path d = temp_dir("csv");
  const fs::path csv = d / "t.csv";
  write_text(csv, "frame,t_us\na.png,10\nb.png,20\n");
  auto ok = read_frame_stamps(csv);
  ASSERT_TRUE(ok) << ok.error().message;
  ASSERT_EQ(ok->size(), 2u);
  EXPECT_EQ((*ok)[1].frame, "b.png");
  EXPECT_EQ((*ok)[1].t, Microseconds(20));

  const std::pair<std::string, std::string> bad[] = {
      {"name,time\na.png,1\n", ":1: expected the header 'frame,t_us'"},
      {"frame,t_us\na.png,1\nb.png,x2\n", ":3: expected a frame name and an integer t_us"},
      {"frame,t_us\na.png,5\nb.png,4\n", ":3: t_us goes backwards (4 after 5)"},
      {"frame,t_us\na.png,5,6\n", ":2: expected two fields"},
      {"frame,t_us\n", ":2: expected at least one frame"},
  };
  for (const auto& [text, message] : bad) {
    write_text(csv, text);
    auto r = read_frame_stamps(csv);
    ASSERT_FALSE(r) << text;
    EXPECT_NE(r.error().message.find(csv.string() + message), std::string::npos)
        << r.error().message;
  }
}

TEST(ImageFolderSource, CsvTimesOrderAndUnreadableImagesAreSkippedAndCounted) {
  const fs::path d = temp_dir("folder");
  for (int i = 0; i < 3; ++i) {
    cv::imwrite((d / ("f" + std::to_string(i) + ".png")).string(),
                cv::Mat(4, 6, CV_8UC3, cv::Scalar(i, i, i)));
  }
  write_text(d / "f9.png", "not a png");
  write_text(d / "t.csv", "frame,t_us\nf0.png,1000\nf9.png,2000\nf1.png,3000\nf2.png,5000\n");
  auto src = open_frame_source({d, d / "t.csv", 0});
  ASSERT_TRUE(src) << src.error().message;
  EXPECT_EQ((*src)->size(), 4u);
  RecordedFrame f;
  std::vector<std::int64_t> times;
  while ((*src)->next(f)) {
    times.push_back(f.t.count());
    EXPECT_EQ(f.image.at<cv::Vec3b>(0, 0)[0], static_cast<std::uint8_t>(f.name[1] - '0'));
  }
  EXPECT_EQ(times, (std::vector<std::int64_t>{1000, 3000, 5000}));
  EXPECT_EQ((*src)->stats().frames, 3u);
  EXPECT_EQ((*src)->stats().skipped, 1u);
  EXPECT_NE((*src)->last_skip().find("f9.png"), std::string::npos);
  ASSERT_TRUE((*src)->rewind());
  ASSERT_TRUE((*src)->next(f));
  EXPECT_EQ(f.name, "f0.png");
}

TEST(ImageFolderSource, FpsTimesFollowSortedNamesAndErrorsAreClear) {
  const fs::path d = temp_dir("fps");
  for (const char* n : {"b.png", "a.png"}) {
    cv::imwrite((d / n).string(), cv::Mat(2, 2, CV_8UC1, cv::Scalar(0)));
  }
  auto src = open_frame_source({d, "", 4.0});
  ASSERT_TRUE(src) << src.error().message;
  RecordedFrame f;
  ASSERT_TRUE((*src)->next(f));
  EXPECT_EQ(f.name, "a.png");
  ASSERT_TRUE((*src)->next(f));
  EXPECT_EQ(f.t, Microseconds(250000));

  auto no_rate = open_frame_source({d, "", 0});
  ASSERT_FALSE(no_rate);
  EXPECT_NE(no_rate.error().message.find("needs fps or a timestamps CSV"), std::string::npos);
  write_text(d / "t.csv", "frame,t_us\nmissing.png,1\n");
  auto missing = open_frame_source({d, d / "t.csv", 0});
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("'missing.png' is not a file"), std::string::npos);
  EXPECT_FALSE(open_frame_source({d / "nope", "", 1}));
}

TEST(VideoFileSource, RealVideoFramesAtTheStatedRate) {
  const fs::path video = fs::path(EVFUSE_OPENCV_SAMPLES_DIR) / "vtest.avi";
  if (!fs::exists(video)) GTEST_SKIP() << video << " missing: apt-get install opencv-doc";
  auto src = open_frame_source({video, "", 0});
  ASSERT_TRUE(src) << src.error().message;
  RecordedFrame f;
  std::uint64_t n = 0;
  Microseconds last{};
  while ((*src)->next(f)) {
    ASSERT_EQ(f.image.size(), cv::Size(768, 576));
    last = f.t;
    ++n;
  }
  EXPECT_EQ(n, 795u);
  EXPECT_EQ(last, Microseconds(794 * 100000));  // vtest.avi states 10 fps
  auto faster = open_frame_source({video, "", 50});
  ASSERT_TRUE(faster);
  ASSERT_TRUE((*faster)->next(f));
  ASSERT_TRUE((*faster)->next(f));
  EXPECT_EQ(f.t, Microseconds(20000));
}

}  // namespace evfuse::vision
