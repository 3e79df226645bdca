#include <gtest/gtest.h>

#include "evfuse/dataset/quality.hpp"

namespace evfuse::dataset {
namespace {

FrameQuality frame(std::size_t rgb, std::vector<int> eb = {}) {
  FrameQuality f;
  f.rgb_labels = rgb;
  f.eb_box_events = std::move(eb);
  return f;
}

TEST(QualityFilter, KeepsConsistentFrames) {
  const QualityFilter filter({});
  const std::vector<FrameQuality> frames = {frame(5, {40, 12}), frame(6, {30}), frame(5),
                                            frame(4, {5, 9})};
  for (const auto& v : filter.process(frames)) EXPECT_FALSE(v) << *v;
}

TEST(QualityFilter, EmptyEventBoxes) {
  const QualityFilter filter({});  // min 5 event pixels, more than half empty: excluded
  const std::vector<FrameQuality> frames = {frame(3, {0, 4, 50}), frame(3, {0, 50}), frame(3, {4})};
  const auto v = filter.process(frames);
  ASSERT_TRUE(v[0]);
  EXPECT_EQ(*v[0], "2 of 3 L-EB boxes hold < 5 event pixels");
  EXPECT_FALSE(v[1]);  // one of two: not more than half
  ASSERT_TRUE(v[2]);
  EXPECT_EQ(*v[2], "1 of 1 L-EB boxes hold < 5 event pixels");
}

TEST(QualityFilter, CountJumpAgainstTheNeighboursMedian) {
  const QualityFilter filter({});  // window 2, jump > max(3, 0.5 * median)
  const std::vector<FrameQuality> frames = {frame(5), frame(5), frame(12), frame(6),
                                            frame(5), frame(9), frame(5)};
  const auto v = filter.process(frames);
  ASSERT_TRUE(v[2]);
  EXPECT_EQ(*v[2], "12 L-RGB labels, neighbours' median 5");
  ASSERT_TRUE(v[5]);  // neighbours {6, 5, 5}: |9 - 5| = 4 > 3
  EXPECT_EQ(*v[5], "9 L-RGB labels, neighbours' median 5");
  // Frame 0: neighbours {5, 12}, median 8.5, limit max(3, 4.25): |5 - 8.5| = 3.5 is kept.
  for (std::size_t i : {0u, 1u, 3u, 4u, 6u}) EXPECT_FALSE(v[i]) << i << ": " << *v[i];
}

TEST(QualityFilter, MissingInputsComeFirst) {
  QualityParams p;
  const QualityFilter filter(p);
  std::vector<FrameQuality> frames = {frame(1, {0}), frame(1, {0}), frame(1)};
  frames[0].has_event_frame = false;
  frames[1].motion_ready = false;
  const auto v = filter.process(frames);
  EXPECT_EQ(*v[0], "no event frame (stamp outside the event recording)");
  EXPECT_EQ(*v[1], "no motion mask yet (first frame of the motion pipeline)");
  EXPECT_FALSE(v[2]);
}

TEST(QualityParams, Ranges) {
  QualityParams p;
  EXPECT_TRUE(p.validate().empty());
  p.max_empty_share = 2;
  p.count_window = -1;
  const auto issues = p.validate();
  ASSERT_EQ(issues.size(), 2u);
  EXPECT_EQ(issues[0].key, "quality.max_empty_share");
  EXPECT_EQ(issues[1].key, "quality.count_window");
}

}  // namespace
}  // namespace evfuse::dataset
