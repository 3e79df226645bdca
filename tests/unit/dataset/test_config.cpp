#include <gtest/gtest.h>

#include "evfuse/dataset/config.hpp"

namespace evfuse::dataset {
namespace {

TEST(LabelConfig, ShippedFileLoadsWithThePapersValues) {
  auto c = config::load<LabelConfig>(std::filesystem::path(EVFUSE_SOURCE_DIR) /
                                     "deploy/config/label.yaml");
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_FLOAT_EQ(c->labels.min_score, 0.80f);
  EXPECT_EQ(c->split, "day:train=0.8,val=0.2");
  EXPECT_EQ(c->motion_config.filename(), "motion.yaml");
  EXPECT_TRUE(std::filesystem::exists(c->event_frames_config));
  EXPECT_TRUE(std::filesystem::exists(c->detector_config));
  EXPECT_TRUE(std::filesystem::exists(c->blend_config));
}

TEST(LabelConfig, BadSplitAndUnknownKeyNameTheLine) {
  const std::string good = std::string(
      "label: {conf: 0.8, moving_fraction: 0.1, min_visible_fraction: 0.2,\n"
      "        min_calibration_overlap: 0.1, split: \"day:train=0.9\"}\n"
      "quality: {min_box_events: 5, max_empty_share: 0.5, count_window: 2, max_count_jump: 3,\n"
      "          max_count_jump_ratio: 0.5}\n"
      "configs: {event_frames: a.yaml, motion: b.yaml, detector: c.yaml, blend: d.yaml}\n");
  auto c = config::load<LabelConfig>(config::Document::parse(good, "label.yaml"));
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("label.yaml:2: key 'label.split'"), std::string::npos)
      << c.error().message;
  EXPECT_NE(c.error().message.find("shares sum to 0.9"), std::string::npos);
  auto u = config::load<LabelConfig>(config::Document::parse(good + "extra: 1\n", "label.yaml"));
  ASSERT_FALSE(u);
  EXPECT_NE(u.error().message.find("extra"), std::string::npos) << u.error().message;
}

}  // namespace
}  // namespace evfuse::dataset
