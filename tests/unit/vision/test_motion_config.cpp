// motion_from_yaml(): every key of the `motion:` section reaches MotionPipeline::Params, errors
// name file:line:key, and deploy/config/motion.yaml is valid.

#include <gtest/gtest.h>

#include <string>

#include "evfuse/config/document.hpp"
#include "evfuse/vision/config.hpp"

namespace evfuse::vision {
namespace {

// Every value differs from the struct defaults, so a key that is not read fails a check.
const char* kAll = R"(motion:
  difference: three_frame
  mask:
    threshold: 31
    blur_kernel: 5
    open_kernel: 7
    close_kernel: 9
  stabilise: false
  camera_motion:
    max_features: 123
    quality_level: 0.02
    min_distance_px: 7.5
    block_size: 5
    lk_window: 15
    lk_levels: 2
    c_px: 0.75
    rule: length
    model: similarity
    scale: 0.25
    min_tracks: 11
    tolerance_px: 0.3
  knn:
    enabled: true
    history: 77
    dist2_threshold: 250.5
    detect_shadows: true
    learning_rate: 0.05
    scale: 0.5
  gate_by_tracks: true
  gate_radius_px: 21
)";

/// @brief Parameters read from the `motion:` section of `text`, or the ConfigError message.
struct Loaded {
  MotionPipeline::Params params;
  std::string error;
  config::Issues issues;
  std::string first_issue;
};

Loaded load_text(const std::string& text) {
  Loaded out;
  auto doc = config::Document::parse(text, "motion_test.yaml");
  EXPECT_TRUE(doc.ok()) << (doc.ok() ? "" : doc.error().message);
  if (!doc.ok()) return out;
  try {
    out.params = motion_from_yaml(doc->root().section("motion"));
    doc->check_unknown_keys();
    out.issues = out.params.validate();
    if (!out.issues.empty()) out.first_issue = doc->format(out.issues.front());
  } catch (const config::ConfigError& e) {
    out.error = e.what();
  }
  return out;
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

TEST(MotionConfig, ReadsEveryKey) {
  const Loaded l = load_text(kAll);
  ASSERT_EQ(l.error, "");
  const MotionPipeline::Params& p = l.params;
  EXPECT_EQ(p.difference, MotionPipeline::Difference::kThreeFrame);
  EXPECT_EQ(p.mask.threshold, 31);
  EXPECT_EQ(p.mask.blur_kernel, 5);
  EXPECT_EQ(p.mask.open_kernel, 7);
  EXPECT_EQ(p.mask.close_kernel, 9);
  EXPECT_FALSE(p.stabilise);
  EXPECT_EQ(p.camera.max_features, 123);
  EXPECT_DOUBLE_EQ(p.camera.quality_level, 0.02);
  EXPECT_DOUBLE_EQ(p.camera.min_distance_px, 7.5);
  EXPECT_EQ(p.camera.block_size, 5);
  EXPECT_EQ(p.camera.lk_window, 15);
  EXPECT_EQ(p.camera.lk_levels, 2);
  EXPECT_DOUBLE_EQ(p.camera.c_px, 0.75);
  EXPECT_EQ(p.camera.rule, FlowRule::kLength);
  EXPECT_EQ(p.camera.model, GlobalModel::kSimilarity);
  EXPECT_DOUBLE_EQ(p.camera.scale, 0.25);
  EXPECT_EQ(p.camera.min_tracks, 11);
  EXPECT_DOUBLE_EQ(p.camera.tolerance_px, 0.3);
  EXPECT_TRUE(p.knn);
  EXPECT_EQ(p.knn_params.history, 77);
  EXPECT_DOUBLE_EQ(p.knn_params.dist2_threshold, 250.5);
  EXPECT_TRUE(p.knn_params.detect_shadows);
  EXPECT_DOUBLE_EQ(p.knn_params.learning_rate, 0.05);
  EXPECT_DOUBLE_EQ(p.knn_params.scale, 0.5);
  EXPECT_TRUE(p.gate_by_tracks);
  EXPECT_EQ(p.gate_radius_px, 21);
  // gate_by_tracks without stabilise is the one issue of this file.
  ASSERT_EQ(l.issues.size(), 1U);
  EXPECT_EQ(l.first_issue,
            "motion_test.yaml:29: key 'motion.gate_by_tracks': needs motion.stabilise (the "
            "tracks come from camera-motion rejection)");
}

TEST(MotionConfig, OtherEnumValues) {
  std::string t = replace(kAll, "difference: three_frame", "difference: two_frame");
  t = replace(t, "rule: length", "rule: residual");
  t = replace(t, "model: similarity", "model: translation");
  const Loaded l = load_text(t);
  ASSERT_EQ(l.error, "");
  EXPECT_EQ(l.params.difference, MotionPipeline::Difference::kTwoFrame);
  EXPECT_EQ(l.params.camera.rule, FlowRule::kResidual);
  EXPECT_EQ(l.params.camera.model, GlobalModel::kTranslation);
  EXPECT_EQ(to_string(l.params.difference), "two_frame");
  EXPECT_EQ(to_string(FlowRule::kLength), "length");
  EXPECT_EQ(to_string(GlobalModel::kSimilarity), "similarity");
}

TEST(MotionConfig, UnknownKeyNamesFileLineAndKey) {
  const Loaded l =
      load_text(replace(kAll, "    lk_levels: 2\n", "    lk_levels: 2\n    lk_leves: 3\n"));
  EXPECT_EQ(l.error,
            "motion_test.yaml:16: key 'motion.camera_motion.lk_leves': unknown key (not "
            "a setting here)");
}

TEST(MotionConfig, BadEnumValues) {
  EXPECT_EQ(load_text(replace(kAll, "difference: three_frame", "difference: four_frame")).error,
            "motion_test.yaml:2: key 'motion.difference': expected one of {two_frame, "
            "three_frame}, got 'four_frame'");
  EXPECT_EQ(load_text(replace(kAll, "rule: length", "rule: longest")).error,
            "motion_test.yaml:17: key 'motion.camera_motion.rule': expected one of {length, "
            "residual}, got 'longest'");
  EXPECT_EQ(load_text(replace(kAll, "model: similarity", "model: affine")).error,
            "motion_test.yaml:18: key 'motion.camera_motion.model': expected one of "
            "{translation, similarity}, got 'affine'");
}

TEST(MotionConfig, MissingAndMistypedKeys) {
  EXPECT_EQ(load_text(replace(kAll, "    history: 77\n", "")).error,
            "motion_test.yaml:22: key 'motion.knn.history': missing (required; see "
            "deploy/config/)");
  EXPECT_EQ(load_text(replace(kAll, "threshold: 31", "threshold: high")).error,
            "motion_test.yaml:4: key 'motion.mask.threshold': expected an integer, got 'high'");
  EXPECT_EQ(load_text(replace(kAll, "enabled: true", "enabled: 2")).error,
            "motion_test.yaml:23: key 'motion.knn.enabled': expected a boolean (true/false), got "
            "'2'");
}

TEST(MotionConfig, RangeIssuesNameTheirLine) {
  std::string t = replace(kAll, "stabilise: false", "stabilise: true");
  EXPECT_TRUE(load_text(t).issues.empty());
  EXPECT_EQ(load_text(replace(t, "scale: 0.25", "scale: 1.5")).first_issue,
            "motion_test.yaml:19: key 'motion.camera_motion.scale': expected a value in [0, 1], "
            "got 1.5");
  EXPECT_EQ(load_text(replace(t, "threshold: 31", "threshold: 300")).first_issue,
            "motion_test.yaml:4: key 'motion.mask.threshold': expected a value in [0, 254], got "
            "300");
  EXPECT_EQ(load_text(replace(t, "history: 77", "history: 0")).first_issue,
            "motion_test.yaml:24: key 'motion.knn.history': expected a value in [1, 1e+06], got 0");
}

TEST(MotionConfig, DeployedConfigIsValid) {
  const std::string path = EVFUSE_SOURCE_DIR "/deploy/config/motion.yaml";
  auto doc = config::Document::open(path);
  ASSERT_TRUE(doc.ok()) << doc.error().message;
  const MotionPipeline::Params p = motion_from_yaml(doc->root().section("motion"));
  const config::Issues issues = p.validate();
  EXPECT_TRUE(issues.empty()) << doc->format(issues.front());
  MotionPipeline pipeline(p);  // constructs (validates again)
  EXPECT_TRUE(pipeline.params().stabilise);
}

}  // namespace
}  // namespace evfuse::vision
