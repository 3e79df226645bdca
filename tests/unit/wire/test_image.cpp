// Image samples: the one validation rule (boundary cases), grey conversion for motion, exact
// copies with padded rows, and mask/frame writes with stamps, ids and checksums.

#include <gtest/gtest.h>

#include <cstring>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "evfuse/core/checksum.hpp"
#include "evfuse/wire/image.hpp"

namespace evfuse::wire {
namespace {

/// @brief A heap Image (the type is 6.9 MB) filled from `m` with row padding `pad` bytes.
std::unique_ptr<msg::Image> image_of(const cv::Mat& m, std::uint32_t encoding, int pad) {
  auto img = std::make_unique<msg::Image>();
  const auto row = static_cast<std::uint32_t>(m.cols * m.channels());
  img->width(static_cast<std::uint32_t>(m.cols));
  img->height(static_cast<std::uint32_t>(m.rows));
  img->step(row + static_cast<std::uint32_t>(pad));
  img->encoding(encoding);
  img->data_size(img->step() * static_cast<std::uint32_t>(m.rows));
  for (int r = 0; r < m.rows; ++r) {
    std::memcpy(img->data().data() + static_cast<std::size_t>(r) * img->step(), m.ptr(r), row);
  }
  return img;
}

cv::Mat pattern(int type) {
  cv::Mat m(37, 53, type);
  cv::randu(m, 0, 256);
  return m;
}

TEST(ImageRule, BoundaryCases) {
  auto img = image_of(pattern(CV_8UC1), EVFUSE_ENCODING_MONO8, 7);  // step 60, row 53
  EXPECT_EQ(check(*img), ImageCheck::kOk);
  img->data_size(60 * 36 + 53);  // exactly step x (height - 1) + row: the last row unpadded
  EXPECT_EQ(check(*img), ImageCheck::kOk);
  img->data_size(60 * 36 + 52);
  EXPECT_EQ(check(*img), ImageCheck::kMalformed);
  img->data_size(60 * 37);
  img->step(53);  // exactly a row
  EXPECT_EQ(check(*img), ImageCheck::kOk);
  img->step(52);
  EXPECT_EQ(check(*img), ImageCheck::kMalformed);
  img->step(60);
  img->width(0);
  EXPECT_EQ(check(*img), ImageCheck::kMalformed);
  img->width(53);
  img->height(0);
  EXPECT_EQ(check(*img), ImageCheck::kMalformed);
  img->height(37);
  img->data_size(EVFUSE_IMAGE_MAX_BYTES + 1);
  EXPECT_EQ(check(*img), ImageCheck::kMalformed);
  img->data_size(60 * 37);
  img->encoding(99);
  EXPECT_EQ(check(*img), ImageCheck::kBadEncoding);
  img->encoding(EVFUSE_ENCODING_BAYER_RG8);
  EXPECT_EQ(check(*img), ImageCheck::kOk);
  EXPECT_EQ(encoding_of(*img), Encoding::kBayerRg8);
  // The largest image: 1920 x 1200 BGR8 fills the sample exactly.
  img->width(1920);
  img->height(1200);
  img->step(5760);
  img->encoding(EVFUSE_ENCODING_BGR8);
  img->data_size(EVFUSE_IMAGE_MAX_BYTES);
  EXPECT_EQ(check(*img), ImageCheck::kOk);
  img->step(5761);
  EXPECT_EQ(check(*img), ImageCheck::kMalformed);
}

// Moved from the motion service's conversion tests (same assertions).
TEST(ImageGray, Bgr8AndMono8WithRowPadding) {
  const cv::Mat bgr = pattern(CV_8UC3);
  cv::Mat expected;
  cv::cvtColor(bgr, expected, cv::COLOR_BGR2GRAY);
  cv::Mat gray;
  ASSERT_EQ(gray_from_msg(*image_of(bgr, EVFUSE_ENCODING_BGR8, 5), bgr.size(), gray),
            ImageCheck::kOk);
  EXPECT_EQ(cv::countNonZero(gray != expected), 0);
  const cv::Mat mono = pattern(CV_8UC1);
  auto img = image_of(mono, EVFUSE_ENCODING_MONO8, 3);
  ASSERT_EQ(gray_from_msg(*img, mono.size(), gray), ImageCheck::kOk);
  EXPECT_EQ(cv::countNonZero(gray != mono), 0);
  img->data()[0] ^= 0xFF;  // gray owns its pixels
  EXPECT_EQ(gray.at<std::uint8_t>(0, 0), mono.at<std::uint8_t>(0, 0));
}

TEST(ImageGray, RejectsOtherEncodingsSizesAndBadStrides) {
  const cv::Mat mono = pattern(CV_8UC1);
  cv::Mat gray;
  EXPECT_EQ(gray_from_msg(*image_of(mono, EVFUSE_ENCODING_BAYER_RG8, 0), mono.size(), gray),
            ImageCheck::kBadEncoding);
  EXPECT_EQ(gray_from_msg(*image_of(mono, EVFUSE_ENCODING_MONO8, 0), {54, 37}, gray),
            ImageCheck::kBadSize);
  auto img = image_of(mono, EVFUSE_ENCODING_MONO8, 0);
  img->step(52);  // shorter than a row
  EXPECT_EQ(gray_from_msg(*img, mono.size(), gray), ImageCheck::kMalformed);
  img = image_of(mono, EVFUSE_ENCODING_MONO8, 0);
  img->data_size(img->data_size() - 1);  // last row incomplete
  EXPECT_EQ(gray_from_msg(*img, mono.size(), gray), ImageCheck::kMalformed);
  const cv::Mat bgr = pattern(CV_8UC3);
  img = image_of(bgr, EVFUSE_ENCODING_BGR8, 0);
  img->encoding(EVFUSE_ENCODING_MONO8);  // fine as MONO8: step covers a row
  EXPECT_EQ(gray_from_msg(*img, bgr.size(), gray), ImageCheck::kOk);
  img->encoding(EVFUSE_ENCODING_BGR8);
  img->step(static_cast<std::uint32_t>(bgr.cols));  // a MONO8 stride for BGR8 data
  EXPECT_EQ(gray_from_msg(*img, bgr.size(), gray), ImageCheck::kMalformed);
  EXPECT_TRUE(gray.empty() || gray.size() == bgr.size());
}

TEST(ImageCopy, CopiesRowsAndKeepsEncodings) {
  auto img = std::make_unique<msg::Image>();
  img->width(3);
  img->height(2);
  img->step(12);  // padded rows
  img->encoding(EVFUSE_ENCODING_BGR8);
  img->data_size(24);
  for (std::size_t i = 0; i < 24; ++i) img->data()[i] = static_cast<std::uint8_t>(i);
  cv::Mat out;
  ASSERT_EQ(from_msg(*img, out), ImageCheck::kOk);
  ASSERT_EQ(out.type(), CV_8UC3);
  EXPECT_EQ(out.at<cv::Vec3b>(1, 2), cv::Vec3b(18, 19, 20));
  img->data()[18] = 0;  // out owns its pixels
  EXPECT_EQ(out.at<cv::Vec3b>(1, 2)[0], 18);
  img->encoding(EVFUSE_ENCODING_MONO8);
  img->data_size(14);  // shorter than step x (height - 1) + width
  EXPECT_EQ(from_msg(*img, out), ImageCheck::kMalformed);
}

TEST(ImageWrite, MaskKeepsStampIdsAndChecksum) {
  cv::Mat mask = pattern(CV_8UC1) > 128;
  auto out = std::make_unique<msg::Image>();
  const ImageMeta meta{{from_wire_ns(1'700'000'000'123'456'789ULL), 42, 7}, Microseconds(0), 991};
  to_msg(mask, meta, *out);
  EXPECT_EQ(out->header().stamp_ns(), 1'700'000'000'123'456'789ULL);
  EXPECT_EQ(out->source_frame_id(), 991U);
  EXPECT_EQ(out->header().seq(), 42U);
  EXPECT_EQ(out->header().sensor_id(), 7U);
  EXPECT_EQ(out->encoding(), EVFUSE_ENCODING_MONO8);
  EXPECT_EQ(out->width(), 53U);
  EXPECT_EQ(out->height(), 37U);
  EXPECT_EQ(out->step(), 53U);
  EXPECT_EQ(out->data_size(), 53U * 37U);
  EXPECT_EQ(out->checksum(), checksum64({out->data().data(), out->data_size()}));
  EXPECT_EQ(wire::checksum_of(*out), out->checksum());
  cv::Mat back;
  ASSERT_EQ(gray_from_msg(*out, mask.size(), back), ImageCheck::kOk);
  EXPECT_EQ(cv::countNonZero(back != mask), 0);
  EXPECT_EQ(meta_of(*out).meta, meta.meta);
}

TEST(ImageWrite, EventFrameKeepsSensorTimeAndBgrRoundTrips) {
  const cv::Mat bgr = pattern(CV_8UC3);
  auto out = std::make_unique<msg::Image>();
  to_msg(bgr, {{from_wire_ns(5), 1, 2}, Microseconds(123'456), 0}, *out);
  EXPECT_EQ(out->sensor_t_us(), 123'456);
  EXPECT_EQ(meta_of(*out).sensor_t, Microseconds(123'456));
  EXPECT_EQ(encoding_of(*out), Encoding::kBgr8);
  cv::Mat back;
  ASSERT_EQ(view(*out, back), ImageCheck::kOk);
  EXPECT_EQ(cv::norm(back, bgr, cv::NORM_INF), 0);
  cv::Mat target = image_target(*out, {4, 2}, 1);
  target.setTo(9);
  finish({{from_wire_ns(6), 3, 4}, Microseconds(0), 77}, false, *out);
  EXPECT_EQ(out->checksum(), 0U);
  EXPECT_EQ(out->data()[7], 9);
  EXPECT_EQ(out->source_frame_id(), 77U);
  EXPECT_EQ(check(*out), ImageCheck::kOk);
}

}  // namespace
}  // namespace evfuse::wire
