#pragma once
/// @file
/// @brief The seven candidates that every test layout holds (make_graphs.py writes the same into
/// the ONNX graphs), their boxes computed by hand, and builders of the output tensors.
///
/// Network 64 x 64, nc = 3, YOLOv7 default anchors; heads p3 8x8 (stride 8), p4 4x4 (16), p5 2x2
/// (32). Raw heads: xy = (2 s - 0.5 + grid) * stride, wh = (2 s)^2 * anchor.

#include <array>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "evfuse/detect/decode.hpp"

namespace evfuse::detect::testing {

/// @brief One candidate: head, anchor, cell, sigmoid outputs, objectness, class scores.
struct Spec {
  int head, anchor, y, x;
  float sx, sy, sw, sh, obj;
  std::array<float, 3> cls;
};

inline constexpr int kNet = 64;
inline constexpr int kNc = 3;
inline constexpr int kNo = 5 + kNc;
inline constexpr std::array<int, 3> kStrides{8, 16, 32};
inline constexpr float kBackgroundLogit = -12.0f;

// Same order as make_graphs.py CANDIDATES; the comments give the decoded box (net px).
inline constexpr std::array<Spec, 7> kSpecs{{
    {0, 1, 2, 5, 0.5f, 0.5f, 0.5f, 0.5f, 0.8f, {0.1f, 0.1f, 0.75f}},    // #1 cx 44 cy 20 19x36
    {0, 1, 2, 4, 0.875f, 0.5f, 0.5f, 0.5f, 0.8f, {0.1f, 0.1f, 0.7f}},   // #2 cx 42
    {0, 1, 2, 6, 0.125f, 0.5f, 0.5f, 0.5f, 0.9f, {0.6f, 0.1f, 0.1f}},   // #3 cx 46
    {1, 0, 1, 2, 0.5f, 0.5f, 0.25f, 0.25f, 0.9f, {0.9f, 0.1f, 0.1f}},   // #4 cx 40 cy 24 9x18.75
    {2, 0, 0, 0, 0.5f, 0.5f, 0.25f, 0.25f, 0.5f, {0.1f, 0.8f, 0.1f}},   // #5 cx 16 cy 16
    {2, 2, 1, 1, 0.5f, 0.5f, 0.25f, 0.25f, 0.9f, {0.2f, 0.1f, 0.1f}},   // #6 score 0.18
    {0, 0, 0, 1, 0.5f, 0.25f, 0.5f, 0.5f, 0.95f, {0.1f, 0.95f, 0.1f}},  // #7 cx 12 cy 0 12x16
}};

/// @brief The decoded candidates #1..#7 (index = number - 1), computed by hand.
inline const std::array<Candidate, 7>& expected_candidates() {
  static const std::array<Candidate, 7> c{{
      {{34.5f, 2.0f, 19.0f, 36.0f}, 0.8f * 0.75f, 2},
      {{32.5f, 2.0f, 19.0f, 36.0f}, 0.8f * 0.7f, 2},
      {{36.5f, 2.0f, 19.0f, 36.0f}, 0.9f * 0.6f, 0},
      {{35.5f, 14.625f, 9.0f, 18.75f}, 0.9f * 0.9f, 0},
      {{-1.75f, 2.25f, 35.5f, 27.5f}, 0.5f * 0.8f, 1},
      {{-9.375f, -2.125f, 114.75f, 100.25f}, 0.9f * 0.2f, 0},
      {{6.0f, -8.0f, 12.0f, 16.0f}, 0.95f * 0.95f, 1},
  }};
  return c;
}

inline float logit(float p) { return static_cast<float>(std::log(p / (1.0 - p))); }

/// @brief Head `h` (1 x 3 x g x g x 8) with the candidates' logits.
inline cv::Mat raw_head(int h) {
  const int g = kNet / kStrides[static_cast<std::size_t>(h)];
  const int sizes[] = {1, 3, g, g, kNo};
  cv::Mat m(5, sizes, CV_32F, cv::Scalar(kBackgroundLogit));
  for (const Spec& s : kSpecs) {
    if (s.head != h) continue;
    float* p = m.ptr<float>() + ((s.anchor * g + s.y) * g + s.x) * kNo;
    const float v[] = {s.sx, s.sy, s.sw, s.sh, s.obj, s.cls[0], s.cls[1], s.cls[2]};
    for (int k = 0; k < kNo; ++k) p[k] = logit(v[k]);
  }
  return m;
}

/// @brief The rows (cx, cy, w, h, obj, cls x3) of the candidates, 1 x 12 x 8 (zero rows after).
inline cv::Mat decoded_rows() {
  const int sizes[] = {1, 12, kNo};
  cv::Mat m(3, sizes, CV_32F, cv::Scalar(0));
  for (std::size_t i = 0; i < kSpecs.size(); ++i) {
    const Candidate& c = expected_candidates()[i];
    const Spec& s = kSpecs[i];
    float* p = m.ptr<float>() + i * kNo;
    const float v[] = {c.box.x + c.box.width / 2,
                       c.box.y + c.box.height / 2,
                       c.box.width,
                       c.box.height,
                       s.obj,
                       s.cls[0],
                       s.cls[1],
                       s.cls[2]};
    std::copy(std::begin(v), std::end(v), p);
  }
  return m;
}

/// @brief YOLOv8's 1 x 7 x 12: (cx, cy, w, h, obj x cls) of decoded_rows(), channel-major.
inline cv::Mat v8_columns() {
  const cv::Mat rows = decoded_rows();
  const int sizes[] = {1, 4 + kNc, 12};
  cv::Mat m(3, sizes, CV_32F, cv::Scalar(0));
  for (int i = 0; i < 12; ++i) {
    const float* r = rows.ptr<float>() + i * kNo;
    for (int c = 0; c < 4; ++c) m.ptr<float>()[c * 12 + i] = r[c];
    for (int c = 0; c < kNc; ++c) m.ptr<float>()[(4 + c) * 12 + i] = r[4] * r[5 + c];
  }
  return m;
}

/// @brief The shape of a Mat as an OutputShape.
inline OutputShape shape_of(const std::string& name, const cv::Mat& m) {
  OutputShape s{name, {}};
  for (int k = 0; k < m.dims; ++k) s.dims.push_back(m.size[k]);
  return s;
}

/// @brief Boxes and scores equal to 1e-4 px / 1e-5, same class.
inline void expect_candidate(const Candidate& got, const Candidate& want, const char* what) {
  EXPECT_NEAR(got.box.x, want.box.x, 1e-4) << what;
  EXPECT_NEAR(got.box.y, want.box.y, 1e-4) << what;
  EXPECT_NEAR(got.box.width, want.box.width, 1e-4) << what;
  EXPECT_NEAR(got.box.height, want.box.height, 1e-4) << what;
  EXPECT_NEAR(got.score, want.score, 1e-5) << what;
  EXPECT_EQ(got.class_id, want.class_id) << what;
}

}  // namespace evfuse::detect::testing
