// motion service adapters: deploy/config/motion.yaml loads, bad values name file:line:key, and
// Image <-> grey frame / mask conversions are exact (strides, encodings, checksums).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <string>

#include <opencv2/imgproc.hpp>

#include "conversion.hpp"
#include "deployed_config.hpp"
#include "evfuse/config/document.hpp"
#include "evfuse/core/checksum.hpp"
#include "params.hpp"

namespace evfuse::motion {
namespace {

const test::DeployedConfig<Params> kFile("motion.yaml");

TEST(MotionParams, DeployedConfigLoads) {
  auto p = config::load<Params>(kFile.path());
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->input.image_topic, "evfuse/rgb/image");
  EXPECT_EQ(p->input.width, 1920);
  EXPECT_EQ(p->input.height, 1200);
  EXPECT_TRUE(p->input.skip_stale);
  EXPECT_EQ(p->processing.opencv_threads, 1);
  EXPECT_EQ(p->output.mask_topic, "evfuse/rgb/motion");
  EXPECT_EQ(p->output.difference_topic, "");
  EXPECT_TRUE(p->output.report_path.empty());
  EXPECT_EQ(p->motion.difference, vision::MotionPipeline::Difference::kTwoFrame);
  EXPECT_TRUE(p->motion.stabilise);
  EXPECT_DOUBLE_EQ(p->motion.camera.c_px, 0.5);  // the paper's C
  EXPECT_DOUBLE_EQ(p->motion.camera.scale, 0.25);
  EXPECT_FALSE(p->motion.knn);
  EXPECT_EQ(p->dds.profiles_file.lexically_normal(),
            std::filesystem::path(EVFUSE_SOURCE_DIR "/deploy/dds/evfuse_profiles.xml"));
}

TEST(MotionParams, ReportPathResolvesAgainstTheFile) {
  auto r = config::load<Params>(config::Document::parse(
      test::replace(kFile.text(), "report_path: \"\"", "report_path: out/motion.json"),
      "motion.yaml", EVFUSE_SOURCE_DIR "/deploy/config"));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->output.report_path.lexically_normal(),
            std::filesystem::path(EVFUSE_SOURCE_DIR "/deploy/config/out/motion.json"));
}

TEST(MotionParams, BadValuesNameFileLineAndKey) {
  const std::string t = kFile.text();
  EXPECT_EQ(kFile.error_of(test::replace(t, "width: 1920", "width: 0")),
            "motion.yaml:" + std::to_string(kFile.line_of("width: 1920")) +
                ": key 'input.width': expected a value in [1, 16384], got 0");
  EXPECT_EQ(kFile.error_of(test::replace(t, "opencv_threads: 1", "opencv_threads: -2")),
            "motion.yaml:" + std::to_string(kFile.line_of("opencv_threads")) +
                ": key 'processing.opencv_threads': expected a value in [0, 64], got -2");
  EXPECT_EQ(kFile.error_of(
                test::replace(t, "difference_topic: \"\"", "difference_topic: evfuse/rgb/motion")),
            "motion.yaml:" + std::to_string(kFile.line_of("difference_topic")) +
                ": key 'output.difference_topic': expected \"\" (off) or a topic other than the "
                "mask and image topics");
  EXPECT_EQ(kFile.error_of(test::replace(t, "threshold: 20", "threshold: 255")),
            "motion.yaml:" + std::to_string(kFile.line_of("threshold: 20")) +
                ": key 'motion.mask.threshold': expected a value in [0, 254], got 255");
  EXPECT_EQ(kFile.error_of(test::replace(t, "rule: residual", "rule: shortest")),
            "motion.yaml:" + std::to_string(kFile.line_of("rule: residual")) +
                ": key 'motion.camera_motion.rule': expected one of {length, residual}, got "
                "'shortest'");
  EXPECT_EQ(kFile.error_of(test::replace(t, "  sensor_id: 0", "  sensor_id: 0\n  sensor_idd: 1")),
            "motion.yaml:" + std::to_string(kFile.line_of("sensor_id") + 1) +
                ": key 'output.sensor_idd': unknown key (not a setting here)");
  EXPECT_EQ(kFile.error_of(test::replace(t, "width: 1920", "width: 16000")),
            "motion.yaml:" + std::to_string(kFile.line_of("width: 1920")) +
                ": key 'input.width': expected width x height <= 6912000 (the mask must fit an "
                "Image)");
}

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

TEST(MotionConversion, Bgr8AndMono8WithRowPadding) {
  const cv::Mat bgr = pattern(CV_8UC3);
  cv::Mat expected;
  cv::cvtColor(bgr, expected, cv::COLOR_BGR2GRAY);
  cv::Mat gray;
  ASSERT_EQ(from_msg(*image_of(bgr, EVFUSE_ENCODING_BGR8, 5), bgr.size(), gray), ImageCheck::kOk);
  EXPECT_EQ(cv::countNonZero(gray != expected), 0);
  const cv::Mat mono = pattern(CV_8UC1);
  auto img = image_of(mono, EVFUSE_ENCODING_MONO8, 3);
  ASSERT_EQ(from_msg(*img, mono.size(), gray), ImageCheck::kOk);
  EXPECT_EQ(cv::countNonZero(gray != mono), 0);
  img->data()[0] ^= 0xFF;  // gray owns its pixels
  EXPECT_EQ(gray.at<std::uint8_t>(0, 0), mono.at<std::uint8_t>(0, 0));
}

TEST(MotionConversion, RejectsOtherEncodingsSizesAndBadStrides) {
  const cv::Mat mono = pattern(CV_8UC1);
  cv::Mat gray;
  EXPECT_EQ(from_msg(*image_of(mono, EVFUSE_ENCODING_BAYER_RG8, 0), mono.size(), gray),
            ImageCheck::kBadEncoding);
  EXPECT_EQ(from_msg(*image_of(mono, EVFUSE_ENCODING_MONO8, 0), {54, 37}, gray),
            ImageCheck::kBadSize);
  auto img = image_of(mono, EVFUSE_ENCODING_MONO8, 0);
  img->step(52);  // shorter than a row
  EXPECT_EQ(from_msg(*img, mono.size(), gray), ImageCheck::kMalformed);
  img = image_of(mono, EVFUSE_ENCODING_MONO8, 0);
  img->data_size(img->data_size() - 1);  // last row incomplete
  EXPECT_EQ(from_msg(*img, mono.size(), gray), ImageCheck::kMalformed);
  const cv::Mat bgr = pattern(CV_8UC3);
  img = image_of(bgr, EVFUSE_ENCODING_BGR8, 0);
  img->encoding(EVFUSE_ENCODING_MONO8);  // fine as MONO8: step covers a row
  EXPECT_EQ(from_msg(*img, bgr.size(), gray), ImageCheck::kOk);
  img->encoding(EVFUSE_ENCODING_BGR8);
  img->step(static_cast<std::uint32_t>(bgr.cols));  // a MONO8 stride for BGR8 data
  EXPECT_EQ(from_msg(*img, bgr.size(), gray), ImageCheck::kMalformed);
  EXPECT_TRUE(gray.empty() || gray.size() == bgr.size());
}

TEST(MotionConversion, MaskToMsgKeepsStampAndChecksum) {
  cv::Mat mask = pattern(CV_8UC1) > 128;
  auto out = std::make_unique<msg::Image>();
  const ImageOrigin origin{from_wire_ns(1'700'000'000'123'456'789ULL), 991};
  to_msg(mask, origin, 42, 7, *out);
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
  cv::Mat back;
  ASSERT_EQ(from_msg(*out, mask.size(), back), ImageCheck::kOk);
  EXPECT_EQ(cv::countNonZero(back != mask), 0);
}

}  // namespace
}  // namespace evfuse::motion
