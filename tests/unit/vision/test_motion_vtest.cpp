// Motion masks on real video (OpenCV's vtest.avi: fixed camera, people walking, 768x576) and the
// camera-shake rejection on synthetic global shifts of its frames.
//
// Reference for "where the people are": the temporal median of 50 frames (every 4th of the first
// 200) is a clean background (nobody stands still); |I_t - background| > 30, opened 3x3, marks
// the people at frame t.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "evfuse/vision/motion.hpp"

namespace {

namespace vis = evfuse::vision;

const std::string kVideo = std::string(EVFUSE_OPENCV_SAMPLES_DIR) + "/vtest.avi";

struct Vtest {
  std::vector<cv::Mat> bgr;
  std::vector<cv::Mat> gray;
  cv::Mat background;
};

const Vtest* load_vtest() {
  static Vtest* v = [] {
    auto* out = new Vtest;
    cv::VideoCapture cap(kVideo);
    if (!cap.isOpened()) return out;
    cv::Mat f;
    while (out->bgr.size() < 200 && cap.read(f)) {
      out->bgr.push_back(f.clone());
      cv::Mat g;
      cv::cvtColor(f, g, cv::COLOR_BGR2GRAY);
      out->gray.push_back(g);
    }
    if (out->gray.size() < 200) return out;
    const cv::Size size = out->gray[0].size();
    out->background.create(size, CV_8UC1);
    std::vector<std::uint8_t> samples;
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) {
        samples.clear();
        for (std::size_t i = 0; i < 200; i += 4)
          samples.push_back(out->gray[i].at<std::uint8_t>(y, x));
        std::nth_element(samples.begin(), samples.begin() + 25, samples.end());
        out->background.at<std::uint8_t>(y, x) = samples[25];
      }
    }
    return out;
  }();
  return v;
}

#define REQUIRE_VTEST(v)                                                                   \
  const Vtest* v = load_vtest();                                                           \
  if (v->gray.size() < 200) {                                                              \
    GTEST_SKIP() << "needs the first 200 frames of " << kVideo << " (Debian: opencv-doc)"; \
  }

cv::Mat people_mask(const Vtest& v, std::size_t t) {
  cv::Mat d;
  cv::absdiff(v.gray[t], v.background, d);
  cv::Mat fg = d > 30;
  cv::morphologyEx(fg, fg, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  return fg;
}

cv::Mat shift(const cv::Mat& img, double dx, double dy, int interp = cv::INTER_LINEAR) {
  cv::Mat out;
  const cv::Matx23d a(1, 0, dx, 0, 1, dy);
  cv::warpAffine(img, out, cv::Mat(a), img.size(), interp, cv::BORDER_REPLICATE);
  return out;
}

// How well `mask` matches the people at t (and t-1: a two-frame difference also marks where a
// person was). precision: fraction of mask pixels within 5 px of a person. recall: fraction of
// people (reference blobs >= 150 px) with at least 10% of their pixels within 5 px of the mask.
struct Score {
  double precision = 0;
  double recall = 0;
  int people = 0;
};

Score score(const cv::Mat& mask, const cv::Mat& ref_t, const cv::Mat& ref_t1) {
  Score s;
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, {11, 11});
  cv::Mat near_people;
  cv::dilate(ref_t | ref_t1, near_people, k);
  const int n = cv::countNonZero(mask);
  s.precision = n == 0 ? 0.0 : cv::countNonZero(mask & near_people) / static_cast<double>(n);
  cv::Mat near_mask;
  cv::dilate(mask, near_mask, k);
  cv::Mat labels;
  cv::Mat stats;
  cv::Mat centroids;
  const int count = cv::connectedComponentsWithStats(ref_t, labels, stats, centroids, 8, CV_32S);
  int found = 0;
  for (int i = 1; i < count; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < 150) continue;
    ++s.people;
    const int hit = cv::countNonZero((labels == i) & near_mask);
    if (hit >= area / 10) ++found;
  }
  s.recall = s.people == 0 ? 1.0 : found / static_cast<double>(s.people);
  return s;
}

vis::MotionPipeline::Params pipeline_params(bool stabilise) {
  vis::MotionPipeline::Params p;
  p.mask.threshold = 20;
  p.mask.open_kernel = 3;
  p.stabilise = stabilise;
  return p;
}

TEST(MotionVtest, TwoFrameMaskCoversTheWalkingPeople) {
  REQUIRE_VTEST(v);
  vis::MotionPipeline pipe(pipeline_params(true));
  double precision = 0;
  double recall = 0;
  double fraction = 0;
  int frames = 0;
  int people = 0;
  for (std::size_t t = 100; t < 160; ++t) {
    const auto& r = pipe.process(v->bgr[t]);
    if (t < 102) continue;  // warm-up
    ASSERT_TRUE(r.ready);
    const Score s = score(r.mask, people_mask(*v, t), people_mask(*v, t - 1));
    precision += s.precision;
    recall += s.recall;
    fraction += r.diagnostics.moving_fraction;
    people += s.people;
    ++frames;
    EXPECT_LT(std::abs(r.diagnostics.camera.shift.x), 0.25) << "t=" << t;
    EXPECT_LT(std::abs(r.diagnostics.camera.shift.y), 0.25) << "t=" << t;
  }
  precision /= frames;
  recall /= frames;
  fraction /= frames;
  std::printf(
      "[vtest two-frame] frames=%d people/frame=%.1f precision=%.3f recall=%.3f "
      "moving=%.4f\n",
      frames, people / static_cast<double>(frames), precision, recall, fraction);
  // Measured (RelWithDebInfo, OpenCV 4.6): precision 0.994, recall 0.988, moving 0.0127.
  EXPECT_GT(precision, 0.95);
  EXPECT_GT(recall, 0.90);
  EXPECT_GT(fraction, 0.003);
  EXPECT_LT(fraction, 0.05);
}

TEST(MotionVtest, ThreeFrameMaskStaysOnThePeople) {
  REQUIRE_VTEST(v);
  auto p = pipeline_params(true);
  p.difference = vis::MotionPipeline::Difference::kThreeFrame;
  vis::MotionPipeline three(p);
  double precision = 0;
  double recall = 0;
  int frames = 0;
  for (std::size_t t = 100; t < 160; ++t) {
    const auto& r = three.process(v->bgr[t]);
    if (t < 102) continue;
    ASSERT_TRUE(r.ready);
    const Score s = score(r.mask, people_mask(*v, t), people_mask(*v, t - 1));
    precision += s.precision;
    recall += s.recall;
    ++frames;
  }
  precision /= frames;
  recall /= frames;
  std::printf("[vtest three-frame] precision=%.3f recall=%.3f\n", precision, recall);
  // Measured: precision 0.997, recall 0.927 (slow walkers overlap themselves less).
  EXPECT_GT(precision, 0.95);
  EXPECT_GT(recall, 0.85);
}

TEST(MotionVtest, KnnRefinementKeepsThePeople) {
  REQUIRE_VTEST(v);
  auto p = pipeline_params(true);
  p.knn = true;
  p.knn_params.history = 40;
  p.knn_params.scale = 0.5;  // keeps the test fast; the benchmark measures full resolution
  vis::MotionPipeline knn(p);
  double precision = 0;
  double recall = 0;
  double removed = 0;
  int frames = 0;
  for (std::size_t t = 50; t < 130; ++t) {
    const auto& r = knn.process(v->bgr[t]);
    if (t < 100) continue;  // background-model warm-up
    const Score s = score(r.mask, people_mask(*v, t), people_mask(*v, t - 1));
    precision += s.precision;
    recall += s.recall;
    removed += 1.0 - r.diagnostics.moving_fraction / r.diagnostics.difference_fraction;
    ++frames;
  }
  precision /= frames;
  recall /= frames;
  removed /= frames;
  std::printf("[vtest two-frame+knn] precision=%.3f recall=%.3f removed=%.3f of the difference\n",
              precision, recall, removed);
  EXPECT_GT(precision, 0.95);
  EXPECT_GT(recall, 0.85);
  EXPECT_GT(removed, 0.0);  // the AND removes something (the ghosts where people were)
}

TEST(MotionCameraShake, GlobalShiftOfStaticFrameIsNotMotion) {
  REQUIRE_VTEST(v);
  const cv::Mat& f = v->bgr[120];
  for (const cv::Point2d d : {cv::Point2d(4, 3), cv::Point2d(-3.5, 2.5), cv::Point2d(5, -5)}) {
    vis::MotionPipeline with(pipeline_params(true));
    vis::MotionPipeline without(pipeline_params(false));
    with.process(f);
    without.process(f);
    const cv::Mat shifted = shift(f, d.x, d.y);
    const auto& rw = with.process(shifted);
    const auto& ro = without.process(shifted);
    std::printf(
        "[shake %+.1f,%+.1f] estimated %+.3f,%+.3f features=%d camera=%d moving=%d "
        "moving_fraction with=%.5f without=%.5f\n",
        d.x, d.y, rw.diagnostics.camera.shift.x, rw.diagnostics.camera.shift.y,
        rw.diagnostics.camera.features, rw.diagnostics.camera.camera_vectors,
        rw.diagnostics.camera.moving_vectors, rw.diagnostics.moving_fraction,
        ro.diagnostics.moving_fraction);
    EXPECT_NEAR(rw.diagnostics.camera.shift.x, d.x, 0.1);
    EXPECT_NEAR(rw.diagnostics.camera.shift.y, d.y, 0.1);
    EXPECT_TRUE(rw.diagnostics.camera.compensated);
    EXPECT_LT(rw.diagnostics.moving_fraction, 1e-3);  // measured: 0
    EXPECT_GT(ro.diagnostics.moving_fraction, 0.05);  // measured: 0.12 .. 0.17
  }
}

TEST(MotionCameraShake, RotationNeedsTheSimilarityModel) {
  REQUIRE_VTEST(v);
  const cv::Mat& f = v->gray[120];
  cv::Mat rot = cv::getRotationMatrix2D({384, 288}, 0.4, 1.0);  // 0.4 deg: ~2.7 px at edges
  rot.at<double>(0, 2) += 3.0;
  cv::Mat moved;
  cv::warpAffine(f, moved, rot, f.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  double fractions[2] = {0, 0};
  for (int m = 0; m < 2; ++m) {
    auto p = pipeline_params(true);
    p.camera.model = m == 0 ? vis::GlobalModel::kTranslation : vis::GlobalModel::kSimilarity;
    vis::MotionPipeline pipe(p);
    pipe.process(f);
    fractions[m] = pipe.process(moved).diagnostics.moving_fraction;
  }
  std::printf("[shake rotation 0.4 deg + 3 px] moving_fraction translation=%.5f similarity=%.5f\n",
              fractions[0], fractions[1]);
  EXPECT_LT(fractions[1], 1e-3);
  EXPECT_GT(fractions[0], fractions[1]);
}

TEST(MotionCameraShake, PeopleAreStillDetectedUnderShake) {
  REQUIRE_VTEST(v);
  const cv::Point2d d(4, 3);
  double base_pr = 0, base_rc = 0, sh_pr = 0, sh_rc = 0, raw_fr = 0, sh_fr = 0, raw_pr = 0;
  double base_fr = 0;
  int pairs = 0;
  for (std::size_t t = 110; t < 150; t += 5) {
    vis::MotionPipeline still(pipeline_params(true));
    vis::MotionPipeline shaken(pipeline_params(true));
    vis::MotionPipeline raw(pipeline_params(false));
    still.process(v->bgr[t - 1]);
    shaken.process(v->bgr[t - 1]);
    raw.process(v->bgr[t - 1]);
    const cv::Mat cur = shift(v->bgr[t], d.x, d.y);
    const auto& rs = still.process(v->bgr[t]);
    const auto& rh = shaken.process(cur);
    const auto& rr = raw.process(cur);
    const Score a = score(rs.mask, people_mask(*v, t), people_mask(*v, t - 1));
    const cv::Mat ref_t = shift(people_mask(*v, t), d.x, d.y, cv::INTER_NEAREST);
    const cv::Mat ref_t1 = shift(people_mask(*v, t - 1), d.x, d.y, cv::INTER_NEAREST);
    const Score b = score(rh.mask, ref_t, ref_t1);
    base_pr += a.precision;
    base_rc += a.recall;
    sh_pr += b.precision;
    sh_rc += b.recall;
    raw_fr += rr.diagnostics.moving_fraction;
    raw_pr += score(rr.mask, ref_t, ref_t1).precision;
    sh_fr += rh.diagnostics.moving_fraction;
    base_fr += rs.diagnostics.moving_fraction;
    ++pairs;
    std::printf(
        "[shake+people t=%zu] est %+.3f,%+.3f moving_vectors=%d fraction=%.4f "
        "(unstabilised %.4f) precision=%.3f recall=%.3f | no shake: precision=%.3f "
        "recall=%.3f\n",
        t, rh.diagnostics.camera.shift.x, rh.diagnostics.camera.shift.y,
        rh.diagnostics.camera.moving_vectors, rh.diagnostics.moving_fraction,
        rr.diagnostics.moving_fraction, b.precision, b.recall, a.precision, a.recall);
  }
  sh_pr /= pairs;
  sh_rc /= pairs;
  sh_fr /= pairs;
  raw_fr /= pairs;
  raw_pr /= pairs;
  base_pr /= pairs;
  base_rc /= pairs;
  base_fr /= pairs;
  std::printf(
      "[shake+people mean] stabilised: precision=%.3f recall=%.3f fraction=%.4f | "
      "unstabilised: precision=%.3f fraction=%.4f | no shake: precision=%.3f "
      "recall=%.3f fraction=%.4f\n",
      sh_pr, sh_rc, sh_fr, raw_pr, raw_fr, base_pr, base_rc, base_fr);
  // Measured: stabilised precision 0.991, recall 1.000, fraction 0.0134 (no shake: identical);
  // unstabilised fraction 0.134, ten times the real motion.
  EXPECT_GT(sh_pr, 0.95);
  EXPECT_GT(sh_rc, 0.90);
  EXPECT_GE(sh_rc, base_rc - 0.05);
  EXPECT_NEAR(sh_fr, base_fr, 0.2 * base_fr);
  EXPECT_LT(raw_pr, 0.5);
  EXPECT_GT(raw_fr, 5 * sh_fr);
}

TEST(MotionCameraShake, ThreeFrameAndTrackGateUnderShake) {
  REQUIRE_VTEST(v);
  // Frames 118, 119, 120 with the camera shaking 0 -> (3, -2) -> (-1, 2).
  const cv::Mat f0 = v->bgr[118];
  const cv::Mat f1 = shift(v->bgr[119], 3, -2);
  const cv::Mat f2 = shift(v->bgr[120], -1, 2);
  const cv::Mat ref_t = shift(people_mask(*v, 120), -1, 2, cv::INTER_NEAREST);
  const cv::Mat ref_t1 = shift(people_mask(*v, 119), -1, 2, cv::INTER_NEAREST);
  auto p = pipeline_params(true);
  p.difference = vis::MotionPipeline::Difference::kThreeFrame;
  vis::MotionPipeline three(p);
  p.difference = vis::MotionPipeline::Difference::kTwoFrame;
  p.gate_by_tracks = true;
  vis::MotionPipeline gated(p);
  for (const cv::Mat* f : {&f0, &f1}) {
    three.process(*f);
    gated.process(*f);
  }
  const auto& r3 = three.process(f2);
  const auto& rg = gated.process(f2);
  ASSERT_TRUE(r3.ready);
  const Score s3 = score(r3.mask, ref_t, ref_t1);
  const Score sg = score(rg.mask, ref_t, ref_t1);
  std::printf("[shake three-frame] est %+.3f,%+.3f precision=%.3f recall=%.3f fraction=%.4f\n",
              r3.diagnostics.camera.shift.x, r3.diagnostics.camera.shift.y, s3.precision, s3.recall,
              r3.diagnostics.moving_fraction);
  std::printf("[shake two-frame gated] precision=%.3f recall=%.3f fraction=%.4f (ungated %.4f)\n",
              sg.precision, sg.recall, rg.diagnostics.moving_fraction,
              rg.diagnostics.difference_fraction);
  EXPECT_NEAR(r3.diagnostics.camera.shift.x, -4.0, 0.1);
  EXPECT_NEAR(r3.diagnostics.camera.shift.y, 4.0, 0.1);
  EXPECT_GT(s3.precision, 0.95);
  EXPECT_GT(s3.recall, 0.80);
  EXPECT_GT(sg.precision, 0.95);
  EXPECT_GT(sg.recall, 0.80);
  EXPECT_LE(rg.diagnostics.moving_fraction, rg.diagnostics.difference_fraction);
}

}  // namespace
