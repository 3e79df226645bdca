// detector service params: deploy/config/detector_{rgb,eb,ef}.yaml load, and bad values (unknown
// keys, an unknown source, ranges) name file:line:key.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "deployed_config.hpp"
#include "detector/params.hpp"
#include "evfuse/config/document.hpp"

namespace evfuse::detector {
namespace {

const test::DeployedConfig<Params> kRgb("detector_rgb.yaml");
const test::DeployedConfig<Params> kEb("detector_eb.yaml");
const test::DeployedConfig<Params> kEf("detector_ef.yaml");

const std::string kRgbModelLine = "model: ../models/rgb.onnx";

/// @brief The deployed text with the ONNX model replaced by an existing file (the ranges, not
/// the model, are under test here: validate() only checks that the model file exists).
std::string with_model(const std::string& text) {
  return test::replace(text, kRgbModelLine, "model: " + kRgb.path());
}

TEST(DetectorParams, DeployedEventConfigLoadsWithTheTrainedEventModel) {
  auto p = config::load<Params>(kEb.path());
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->service.name, "detector_eb");
  EXPECT_EQ(p->input.image_topic, "evfuse/events/frame");
  EXPECT_EQ(p->output.detections_topic, "evfuse/detections/eb");
  EXPECT_EQ(p->output.source, Source::kEvents);
  EXPECT_EQ(source_bit(p->output.source), kSourceEvents);
  EXPECT_EQ(p->detector.backend, detect::DetectorParams::Kind::kOnnx);
  EXPECT_EQ(p->detector.onnx.model.lexically_normal(),
            std::filesystem::path(EVFUSE_SOURCE_DIR "/deploy/models/eb.onnx"));
  // The weight-free baseline is the one line `backend: cluster` away.
  EXPECT_EQ(p->detector.cluster.background, 127);
  EXPECT_EQ(p->detector.cluster.class_name, "CAR");
  EXPECT_DOUBLE_EQ(p->detector.cluster.eps, 30.0);
  EXPECT_EQ(p->processing.stats_window_frames, 256);
  EXPECT_TRUE(p->output.report_path.empty());
}

TEST(DetectorParams, DeployedRgbAndBlendedConfigsLoad) {
  for (const auto* f : {&kRgb, &kEf}) {
    const std::string model = EVFUSE_SOURCE_DIR "/deploy/models/rgb.onnx";
    ASSERT_TRUE(std::filesystem::exists(model)) << "the shipped model is missing: " << model;
    EXPECT_EQ(f->error_of(f->text()), "") << f->path();
    auto p = config::load<Params>(config::Document::parse(
        with_model(f->text()), std::filesystem::path(f->path()).filename().string(),
        test::DeployedConfig<Params>::dir()));
    ASSERT_TRUE(p.ok()) << p.error().message;
    EXPECT_EQ(p->detector.backend, detect::DetectorParams::Kind::kOnnx);
    EXPECT_FLOAT_EQ(p->detector.onnx.conf_threshold, 0.3f);  // the paper's
    EXPECT_FLOAT_EQ(p->detector.onnx.iou_threshold, 0.45f);  // the paper's
    EXPECT_EQ(p->detector.onnx.input_size, cv::Size(0, 0));
    EXPECT_TRUE(p->detector.onnx.anchors.empty());
  }
  auto rgb = config::load<Params>(
      config::Document::parse(with_model(kRgb.text()), "detector_rgb.yaml", kRgb.dir()));
  ASSERT_TRUE(rgb.ok());
  EXPECT_EQ(rgb->output.source, Source::kRgb);
  EXPECT_EQ(rgb->input.image_topic, "evfuse/rgb/image");
  EXPECT_EQ(rgb->output.detections_topic, "evfuse/detections/rgb");
  auto ef = config::load<Params>(
      config::Document::parse(with_model(kEf.text()), "detector_ef.yaml", kEf.dir()));
  ASSERT_TRUE(ef.ok());
  EXPECT_EQ(ef->output.source, Source::kBlended);
  EXPECT_EQ(source_bit(ef->output.source), kSourceBlended);
  EXPECT_EQ(ef->input.image_topic, "evfuse/fusion/blended");
  EXPECT_EQ(ef->output.detections_topic, "evfuse/detections/ef");
}

TEST(DetectorParams, UnknownKeysNameFileAndLine) {
  const std::string t = kEb.text();
  EXPECT_EQ(kEb.error_of(test::replace(t, "  source: eb", "  source: eb\n  sourc: rgb")),
            "detector_eb.yaml:" + std::to_string(kEb.line_of("  source: eb") + 1) +
                ": key 'output.sourc': unknown key (not a setting here)");
  EXPECT_EQ(kEb.error_of(test::replace(t, "    class_name: CAR", "    class_name: CAR\n    k: 1")),
            "detector_eb.yaml:" + std::to_string(kEb.line_of("    class_name: CAR") + 1) +
                ": key 'detector.cluster.k': unknown key (not a setting here)");
}

TEST(DetectorParams, BadSourceAndRangesNameFileLineAndKey) {
  const std::string t = kEb.text();
  EXPECT_EQ(kEb.error_of(test::replace(t, "  source: eb", "  source: lidar")),
            "detector_eb.yaml:" + std::to_string(kEb.line_of("  source: eb")) +
                ": key 'output.source': expected rgb | eb | ef, got 'lidar'");
  EXPECT_EQ(kEb.error_of(test::replace(t, "stats_window_frames: 256", "stats_window_frames: 4")),
            "detector_eb.yaml:" + std::to_string(kEb.line_of("stats_window_frames")) +
                ": key 'processing.stats_window_frames': expected a value in [16, 65536], got 4");
  EXPECT_EQ(kEb.error_of(test::replace(t, "detections_topic: evfuse/detections/eb",
                                       "detections_topic: evfuse/events/frame")),
            "detector_eb.yaml:" + std::to_string(kEb.line_of("detections_topic")) +
                ": key 'output.detections_topic': expected a topic other than the image topic");
  EXPECT_EQ(kEb.error_of(test::replace(t, "image_topic: evfuse/events/frame", "image_topic: \"\"")),
            "detector_eb.yaml:" + std::to_string(kEb.line_of("image_topic")) +
                ": key 'input.image_topic': expected a topic");
  const std::string r = with_model(kRgb.text());
  EXPECT_EQ(kRgb.error_of(test::replace(r, "max_detections: 300", "max_detections: 600")),
            "detector_rgb.yaml:" + std::to_string(kRgb.line_of("max_detections")) +
                ": key 'detector.onnx.max_detections': expected at most 512 (the capacity of one "
                "detections sample)");
  EXPECT_EQ(kRgb.error_of(test::replace(r, "conf_threshold: 0.3", "conf_threshold: 1.5")),
            "detector_rgb.yaml:" + std::to_string(kRgb.line_of("conf_threshold")) +
                ": key 'detector.onnx.conf_threshold': expected a value in [0, 1], got 1.5");
  EXPECT_EQ(kRgb.error_of(test::replace(r, "  backend: onnx", "  backend: yolo")),
            "detector_rgb.yaml:" + std::to_string(kRgb.line_of("  backend: onnx")) +
                ": key 'detector.backend': expected one of {onnx, cluster}, got 'yolo'");
}

// The cluster backend does not need the ONNX model; the ONNX one names the missing file.
TEST(DetectorParams, OnlyTheChosenBackendIsChecked) {
  const std::string t = kEb.text();
  const std::string onnx =
      test::replace(t, "model: ../models/eb.onnx", "model: ../models/none.onnx");
  EXPECT_EQ(kEb.error_of(test::replace(onnx, "  backend: onnx", "  backend: cluster")), "");
  EXPECT_EQ(kEb.error_of(onnx).substr(0, kEb.error_of(onnx).find(": model file not found")),
            "detector_eb.yaml:" + std::to_string(kEb.line_of("model: ../models/eb.onnx")) +
                ": key 'detector.onnx.model'");
}

TEST(DetectorParams, SourceNamesAndBits) {
  EXPECT_STREQ(to_string(Source::kRgb), "rgb");
  EXPECT_STREQ(to_string(Source::kEvents), "eb");
  EXPECT_STREQ(to_string(Source::kBlended), "ef");
  EXPECT_EQ(source_bit(Source::kRgb), kSourceRgb);
  EXPECT_EQ(source_bit(Source::kEvents), kSourceEvents);
  EXPECT_EQ(source_bit(Source::kBlended), kSourceBlended);
}

}  // namespace
}  // namespace evfuse::detector
