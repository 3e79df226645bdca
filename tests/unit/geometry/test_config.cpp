// YAML of the event -> RGB transform: both file layouts read back exactly what was written.

#include "evfuse/geometry/config.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace evfuse::geometry {
namespace {

// Entries that need all 17 significant digits.
const cv::Matx33d kMatrix(2.4912345678901234, 0.043219876543210987, 101.12345678901234,
                          -0.043219876543210987, 2.4912345678901234, -19.876543210987654,
                          1.2345678901234567e-5, -9.8765432109876543e-6, 1);

config::Document parse(const std::string& text) {
  auto doc = config::Document::parse(text, "test.yaml");
  EXPECT_TRUE(doc.ok()) << (doc.ok() ? "" : doc.error().message);
  return std::move(doc.value());
}

TEST(GeometryYaml, EmitterRoundTripIsExact) {
  for (const EventToRgb& t : {EventToRgb(TransformModel::kHomography, kMatrix),
                              EventToRgb(TransformModel::kAffine,
                                         cv::Matx33d(2.5, 0.1, 100, -0.05, 2.4, -20, 0, 0, 1))}) {
    YAML::Emitter y;
    y.SetDoublePrecision(17);  // as the calibration result is written
    y << YAML::BeginMap;
    emit_event_to_rgb(y, t);
    y << YAML::EndMap;
    const config::Document doc = parse(y.c_str());
    const EventToRgb back = event_to_rgb_from_yaml(doc.root());
    EXPECT_EQ(back, t) << y.c_str();
    EXPECT_NO_THROW(doc.check_unknown_keys());
  }
}

TEST(GeometryYaml, EmitsTheCalibrationResultLayout) {
  YAML::Emitter y;
  y << YAML::BeginMap;
  emit_event_to_rgb(y,
                    EventToRgb(TransformModel::kAffine, cv::Matx33d(2, 0, 1, 0, 2, -1, 0, 0, 1)));
  y << YAML::EndMap;
  EXPECT_EQ(std::string(y.c_str()), "model: affine\ntransform: [2, 0, 1, 0, 2, -1, 0, 0, 1]");
}

TEST(GeometryYaml, GroundTruthTextRoundTripIsExact) {
  const std::string text =
      "transform: " + matrix_flow_text(kMatrix) + "\ntransform_model: homography\n";
  const config::Document doc = parse(text);
  const EventToRgb back = event_to_rgb_from_yaml(doc.root(), "transform_model");
  EXPECT_EQ(back, EventToRgb(TransformModel::kHomography, kMatrix)) << text;
  EXPECT_EQ(matrix_flow_text(cv::Matx33d::eye()), "[1, 0, 0, 0, 1, 0, 0, 0, 1]");
  EXPECT_EQ(matrix_flow_text(cv::Matx33d(0.1, -2.5, 1e-5, 0, 1, 0, 0, 0, 1)),
            "[0.1, -2.5, 1e-05, 0, 1, 0, 0, 0, 1]");
}

TEST(GeometryYaml, ReadsEitherFileFromDisk) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("evfuse-geometry-test-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir / "gt.yaml")
        << "format: evfuse.calibration.v1\ntransform: " << matrix_flow_text(kMatrix)
        << "\ntransform_model: homography\nevent_width: 640\n";
    YAML::Emitter y;
    y.SetDoublePrecision(17);
    y << YAML::BeginMap << YAML::Key << "status" << YAML::Value << "ok";
    emit_event_to_rgb(y,
                      EventToRgb(TransformModel::kAffine, cv::Matx33d(3, 0, 10, 0, 3, 5, 0, 0, 1)));
    y << YAML::EndMap;
    std::ofstream(dir / "result.yaml") << y.c_str() << "\n";
  }
  const auto gt = read_event_to_rgb_yaml(dir / "gt.yaml");
  ASSERT_TRUE(gt.ok()) << gt.error().message;
  EXPECT_EQ(gt.value(), EventToRgb(TransformModel::kHomography, kMatrix));
  const auto result = read_event_to_rgb_yaml(dir / "result.yaml");
  ASSERT_TRUE(result.ok()) << result.error().message;
  EXPECT_EQ(result.value(),
            EventToRgb(TransformModel::kAffine, cv::Matx33d(3, 0, 10, 0, 3, 5, 0, 0, 1)));
  EXPECT_FALSE(read_event_to_rgb_yaml(dir / "missing.yaml").ok());
  std::filesystem::remove_all(dir);
}

TEST(GeometryYaml, BadValuesNameTheKey) {
  const config::Document short_list = parse("transform: [1, 2, 3]\nmodel: affine\n");
  try {
    (void)event_to_rgb_from_yaml(short_list.root());
    FAIL() << "expected a ConfigError";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("expected 9 numbers, got 3"), std::string::npos)
        << e.what();
  }
  const config::Document bad_model = parse("transform: [1, 0, 0, 0, 1, 0, 0, 0, 1]\nmodel: x\n");
  try {
    (void)model_from_yaml(bad_model.root(), "model");
    FAIL() << "expected a ConfigError";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("expected one of {affine, homography}, got 'x'"),
              std::string::npos)
        << e.what();
  }
  const config::Document matrix_only = parse("transform: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n");
  EXPECT_EQ(matrix_from_yaml(matrix_only.root(), "transform"), cv::Matx33d::eye());
}

}  // namespace
}  // namespace evfuse::geometry
