#include <gtest/gtest.h>

#include "candidates.hpp"
#include "evfuse/detect/decode.hpp"

namespace evfuse::detect {
namespace {

using testing::expect_candidate;
using testing::expected_candidates;

const cv::Size kNet64{64, 64};

std::vector<OutputShape> shapes(std::initializer_list<std::pair<const char*, std::vector<int>>> l) {
  std::vector<OutputShape> out;
  for (const auto& [name, dims] : l) out.push_back({name, dims});
  return out;
}

/// @brief Candidates #n (1-based) of the shared table.
std::vector<Candidate> pick(std::initializer_list<int> numbers) {
  std::vector<Candidate> out;
  for (int n : numbers) out.push_back(expected_candidates()[static_cast<std::size_t>(n - 1)]);
  return out;
}

void expect_candidates(const std::vector<Candidate>& got, const std::vector<Candidate>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    expect_candidate(got[i], want[i], ("candidate " + std::to_string(i)).c_str());
  }
}

TEST(DecodeLayout, RawHeadsSortedByStrideWhateverTheOrder) {
  const auto plan = plan_layout(
      shapes({{"a", {1, 3, 2, 2, 8}}, {"b", {1, 3, 8, 8, 8}}, {"c", {1, 3, 4, 4, 8}}}), kNet64);
  ASSERT_TRUE(plan) << plan.error().message;
  EXPECT_EQ(plan->layout, Layout::kYoloV7Raw);
  EXPECT_EQ(plan->num_classes, 3);
  EXPECT_EQ(plan->order, (std::vector<int>{1, 2, 0}));
  EXPECT_EQ(plan->strides, (std::vector<int>{8, 16, 32}));
  ASSERT_EQ(plan->anchors.size(), 3u);
  EXPECT_EQ(plan->anchors[2][2], cv::Size2f(459, 401));
  EXPECT_EQ(to_string(plan->layout), "yolov7_raw");
}

TEST(DecodeLayout, DecodedAndYoloV8ByShape) {
  auto p = plan_layout(shapes({{"output", {1, 25200, 85}}}), {640, 640});
  ASSERT_TRUE(p);
  EXPECT_EQ(p->layout, Layout::kDecoded);
  EXPECT_EQ(p->num_classes, 80);
  p = plan_layout(shapes({{"output0", {1, 84, 8400}}}), {640, 640});
  ASSERT_TRUE(p);
  EXPECT_EQ(p->layout, Layout::kYoloV8);
  EXPECT_EQ(p->num_classes, 80);
  // 1 x 8 x 20: (4 + 4) x 20 with 8 < 20 is YOLOv8; 1 x 20 x 8 is 20 rows of 5 + 3.
  p = plan_layout(shapes({{"o", {1, 8, 20}}}), kNet64);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->layout, Layout::kYoloV8);
  EXPECT_EQ(p->num_classes, 4);
  p = plan_layout(shapes({{"o", {1, 20, 8}}}), kNet64);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->layout, Layout::kDecoded);
  EXPECT_EQ(p->num_classes, 3);
  // Older YOLOv5 exports: the decoded tensor beside its raw heads; the decoded one is used.
  p = plan_layout(shapes({{"h1", {1, 3, 8, 8, 8}}, {"out", {1, 252, 8}}, {"h2", {1, 3, 4, 4, 8}}}),
                  kNet64);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->layout, Layout::kDecoded);
  EXPECT_EQ(p->output, 1);
}

TEST(DecodeLayout, End2EndIsRejectedNamingEveryOutput) {
  const auto p = plan_layout(shapes({{"num_dets", {1, 1}},
                                     {"det_boxes", {1, 100, 4}},
                                     {"det_scores", {1, 100}},
                                     {"det_classes", {1, 100}}}),
                             {640, 640});
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().message,
            "unsupported output layout (outputs: num_dets 1x1, det_boxes 1x100x4, det_scores "
            "1x100, det_classes 1x100): expected three raw heads 1xAxHxWx(5+nc), one 1xNx(5+nc) "
            "or one 1x(4+nc)xN");
}

TEST(DecodeLayout, InconsistentOrIncompleteLayoutsAreErrors) {
  auto p = plan_layout(shapes({{"a", {1, 3, 8, 8, 8}}, {"b", {1, 3, 4, 4, 9}}}), kNet64);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("inconsistent class counts"), std::string::npos);
  EXPECT_NE(p.error().message.find("a 1x3x8x8x8, b 1x3x4x4x9"), std::string::npos);
  p = plan_layout(shapes({{"a", {1, 3, 8, 8, 8}}}), kNet64);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("a 1x3x8x8x8"), std::string::npos);
  p = plan_layout(shapes({{"a", {1, 20, 8}}, {"b", {1, 20, 8}}}), kNet64);
  ASSERT_FALSE(p);
  p = plan_layout({}, kNet64);
  ASSERT_FALSE(p);
  // A grid that is not net / stride, and two heads of one stride.
  p = plan_layout(shapes({{"a", {1, 3, 7, 7, 8}}, {"b", {1, 3, 4, 4, 8}}}), kNet64);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("head a is not a 64x64 network's grid"), std::string::npos);
  p = plan_layout(shapes({{"a", {1, 3, 8, 8, 8}}, {"b", {1, 3, 8, 8, 8}}}), kNet64);
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("two heads with stride 8"), std::string::npos);
}

TEST(DecodeLayout, AnchorsMustMatchTheHeads) {
  const auto heads = shapes({{"a", {1, 3, 8, 8, 8}}, {"b", {1, 3, 4, 4, 8}}});
  auto p = plan_layout(heads, kNet64);  // 2 heads, 3 default anchor sets
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().message,
            "the model has 2 raw heads (a 1x3x8x8x8, b 1x3x4x4x8) but 3 anchor sets are given");
  const std::vector<Anchors> two_each{{{10, 13}, {16, 30}}, {{30, 61}, {62, 45}}};
  p = plan_layout(heads, kNet64, two_each);
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().message, "head a 1x3x8x8x8 (stride 8) has 3 anchors but anchor set 0 has 2");
  const std::vector<Anchors> custom{{{1, 2}, {3, 4}, {5, 6}}, {{7, 8}, {9, 10}, {11, 12}}};
  p = plan_layout(heads, kNet64, custom);
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p->anchors, custom);
}

LayoutPlan raw_plan(const std::vector<cv::Mat>& outs) {
  std::vector<OutputShape> s;
  for (std::size_t i = 0; i < outs.size(); ++i) {
    s.push_back(testing::shape_of("o" + std::to_string(i), outs[i]));
  }
  auto p = plan_layout(s, kNet64);
  EXPECT_TRUE(p) << p.error().message;
  return p.value();
}

TEST(Decode, RawHeadsGiveTheHandComputedBoxes) {
  const std::vector<cv::Mat> outs{testing::raw_head(0), testing::raw_head(1), testing::raw_head(2)};
  const LayoutPlan plan = raw_plan(outs);
  // Tensor order: p3 anchor 0 (#7), anchor 1 (#2 x=4, #1 x=5, #3 x=6), p4 (#4), p5 (#5, #6).
  expect_candidates(decode(plan, outs, 0.3f), pick({7, 2, 1, 3, 4, 5}));
  // #6 has objectness 0.9 but score 0.9 x 0.2 = 0.18: only a lower threshold keeps it.
  expect_candidates(decode(plan, outs, 0.1f), pick({7, 2, 1, 3, 4, 5, 6}));
  expect_candidates(decode(plan, outs, 0.5f), pick({7, 2, 1, 3, 4}));
}

TEST(Decode, ShuffledRawHeadsGiveTheSameCandidates) {
  const std::vector<cv::Mat> outs{testing::raw_head(2), testing::raw_head(0), testing::raw_head(1)};
  const LayoutPlan plan = raw_plan(outs);
  EXPECT_EQ(plan.order, (std::vector<int>{1, 2, 0}));
  expect_candidates(decode(plan, outs, 0.3f), pick({7, 2, 1, 3, 4, 5}));
}

TEST(Decode, DecodedRowsAndYoloV8Columns) {
  const std::vector<cv::Mat> rows{testing::decoded_rows()};
  auto plan = plan_layout({testing::shape_of("output", rows[0])}, kNet64);
  ASSERT_TRUE(plan);
  ASSERT_EQ(plan->layout, Layout::kDecoded);
  expect_candidates(decode(plan.value(), rows, 0.3f), pick({1, 2, 3, 4, 5, 7}));
  expect_candidates(decode(plan.value(), rows, 0.5f), pick({1, 2, 3, 4, 7}));
  const std::vector<cv::Mat> cols{testing::v8_columns()};
  plan = plan_layout({testing::shape_of("output0", cols[0])}, kNet64);
  ASSERT_TRUE(plan);
  ASSERT_EQ(plan->layout, Layout::kYoloV8);
  expect_candidates(decode(plan.value(), cols, 0.3f), pick({1, 2, 3, 4, 5, 7}));
  expect_candidates(decode(plan.value(), cols, 0.1f), pick({1, 2, 3, 4, 5, 6, 7}));
}

TEST(Decode, BestClassWinsAndTiesGoToTheLowerId) {
  const int sizes[] = {1, 9, 8};
  cv::Mat m(3, sizes, CV_32F, cv::Scalar(0));
  const float row[] = {10, 10, 4, 4, 0.5f, 0.4f, 0.8f, 0.8f};
  std::copy(std::begin(row), std::end(row), m.ptr<float>());
  LayoutPlan plan;
  plan.layout = Layout::kDecoded;
  plan.num_classes = 3;
  const auto c = decode(plan, {m}, 0.0f);
  ASSERT_EQ(c.size(), 9u);  // zero rows score 0 >= 0
  EXPECT_EQ(c[0].class_id, 1);
  EXPECT_FLOAT_EQ(c[0].score, 0.4f);
  EXPECT_EQ(c[0].box, (Box{8, 8, 4, 4}));
}

TEST(Nms, ClassAwareGreedySuppression) {
  // #2 overlaps #1 (same class 2, IoU 17/21) and goes; #3 overlaps #1 as much but is class 0;
  // #7 lies far from #5 (IoU 0.06): both stay.
  const auto kept = nms(pick({7, 2, 1, 3, 4, 5}), 0.45f);
  expect_candidates(kept, pick({7, 4, 1, 3, 5}));
  // With a threshold above 17/21 nothing overlaps enough.
  expect_candidates(nms(pick({7, 2, 1, 3, 4, 5}), 0.85f), pick({7, 4, 1, 2, 3, 5}));
  expect_candidates(nms(pick({7, 2, 1, 3, 4, 5}), 0.45f, 2), pick({7, 4}));
}

TEST(Nms, TiesKeepLowerClassThenEarlierCandidate) {
  const Box a{0, 0, 10, 10};
  const Box b{1, 0, 10, 10};  // IoU 90 / 110 with a
  const std::vector<Candidate> c{{b, 0.5f, 1}, {a, 0.5f, 1}, {a, 0.5f, 0}, {b, 0.7f, 0}};
  const auto kept = nms(c, 0.5f);
  ASSERT_EQ(kept.size(), 2u);
  // Class 0: b (0.7) suppresses a. Class 1: b and a tie at 0.5; b comes first and stays.
  EXPECT_EQ(kept[0].box, b);
  EXPECT_EQ(kept[0].class_id, 0);
  EXPECT_EQ(kept[1].box, b);
  EXPECT_EQ(kept[1].class_id, 1);
  const std::vector<Candidate> nan{{a, std::nanf(""), 0}, {b, 0.2f, 1}};
  ASSERT_EQ(nms(nan, 0.5f).size(), 1u);
}

}  // namespace
}  // namespace evfuse::detect
