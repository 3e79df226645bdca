// motion service adapters: deploy/config/motion.yaml loads and bad values name file:line:key
// (the Image conversions moved to tests/unit/wire/test_image.cpp).

#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "deployed_config.hpp"
#include "evfuse/config/document.hpp"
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
      test::replace(kFile.text(), "report_path: \"\"", "report_path: ./motion.json"), "motion.yaml",
      EVFUSE_SOURCE_DIR "/deploy/config"));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->output.report_path,
            std::filesystem::path(EVFUSE_SOURCE_DIR "/deploy/config/motion.json"));
  // A report_path with '..' overwrote a file outside the service's folders: refused.
  const std::string line = "report_path: \"\"";
  EXPECT_EQ(
      kFile.error_of(test::replace(kFile.text(), line, "report_path: ../systemd/motion.json")),
      "motion.yaml:" + std::to_string(kFile.line_of(line)) +
          ": key 'output.report_path': expected an output path without '..' (under this "
          "file's folder or absolute), got '../systemd/motion.json'");
}

// A report that cannot be written was lost silently at exit: refused before the start now.
TEST(MotionParams, ReportPathMustBeWritable) {
  const std::string line = "report_path: \"\"";
  const std::string at =
      "motion.yaml:" + std::to_string(kFile.line_of(line)) + ": key 'output.report_path': ";
  EXPECT_EQ(kFile.error_of(test::replace(kFile.text(), line, "report_path: /nonexistent/r.json")),
            at + "expected a file in an existing folder, got '/nonexistent/r.json'");
  EXPECT_EQ(kFile.error_of(test::replace(kFile.text(), line, "report_path: /tmp")),
            at + "expected a file, got the folder '/tmp'");
  if (geteuid() != 0) {
    EXPECT_EQ(kFile.error_of(test::replace(kFile.text(), line, "report_path: /proc/r.json")),
              at + "expected a file in a writable folder, got '/proc/r.json'");
  }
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

}  // namespace
}  // namespace evfuse::motion
