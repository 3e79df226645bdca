// Cost per 1920x1200 frame (the Basler acA1920-50gc's size) of the motion stages, on one core
// (cv::setNumThreads(1)). Frames: the first 16 of OpenCV's vtest.avi upscaled to 1920x1200, or
// a synthetic textured scene with moving blobs when the video is missing. Each iteration feeds
// the next frame of the loop, so every stage sees real frame-to-frame change.

#include <cstdio>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "evfuse/vision/motion.hpp"

namespace {

namespace vis = evfuse::vision;

const cv::Size kSize(1920, 1200);

struct Frames {
  std::vector<cv::Mat> bgr;
  std::vector<cv::Mat> gray;
};

const Frames& frames() {
  static const Frames all = [] {
    Frames out;
    cv::VideoCapture cap(std::string(EVFUSE_OPENCV_SAMPLES_DIR) + "/vtest.avi");
    cv::Mat img;
    while (out.bgr.size() < 16 && cap.isOpened() && cap.read(img)) {
      cv::Mat big;
      cv::resize(img, big, kSize, 0, 0, cv::INTER_LINEAR);
      out.bgr.push_back(big);
    }
    if (out.bgr.empty()) {
      std::fprintf(stderr, "vtest.avi not found: using synthetic frames\n");
      cv::Mat base(kSize, CV_8UC3);
      cv::RNG(1).fill(base, cv::RNG::UNIFORM, 0, 256);
      cv::GaussianBlur(base, base, {0, 0}, 3);
      for (int i = 0; i < 16; ++i) {
        cv::Mat f = base.clone();
        for (int k = 0; k < 8; ++k) {
          cv::circle(f, {200 + 200 * k + 6 * i, 300 + 80 * k}, 60, cv::Scalar(40 * k, 200, 90), -1);
        }
        out.bgr.push_back(f);
      }
    }
    for (const cv::Mat& b : out.bgr) {
      cv::Mat g;
      cv::cvtColor(b, g, cv::COLOR_BGR2GRAY);
      out.gray.push_back(g);
    }
    return out;
  }();
  return all;
}

template <class Fn>
void run(benchmark::State& state, bool bgr, Fn&& step) {
  cv::setNumThreads(1);
  const Frames& f = frames();
  const std::vector<cv::Mat>& in = bgr ? f.bgr : f.gray;
  std::size_t i = 0;
  for (int w = 0; w < 4; ++w) step(in[i++ % in.size()]);  // fill history, allocate buffers
  for (auto _ : state) step(in[i++ % in.size()]);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void BM_TwoFrame(benchmark::State& state) {
  vis::DifferenceParams p;
  p.open_kernel = static_cast<int>(state.range(1));
  vis::TwoFrameMotion m(p);
  cv::Mat mask;
  run(state, state.range(0) != 0, [&](const cv::Mat& f) { m.process(f, mask); });
}
BENCHMARK(BM_TwoFrame)
    ->ArgNames({"bgr", "open"})
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({1, 3})
    ->Unit(benchmark::kMillisecond);

void BM_ThreeFrame(benchmark::State& state) {
  vis::ThreeFrameMotion m(vis::DifferenceParams{});
  cv::Mat mask;
  run(state, state.range(0) != 0, [&](const cv::Mat& f) { m.process(f, mask); });
}
BENCHMARK(BM_ThreeFrame)->ArgNames({"bgr"})->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_Knn(benchmark::State& state) {
  vis::KnnRefinement::Params p;
  p.scale = static_cast<double>(state.range(0)) / 100.0;
  vis::KnnRefinement knn(p);
  cv::Mat fg;
  run(state, false, [&](const cv::Mat& f) { knn.update(f, fg); });
}
BENCHMARK(BM_Knn)->ArgNames({"scale%"})->Arg(100)->Arg(50)->Unit(benchmark::kMillisecond);

void BM_CameraMotion(benchmark::State& state) {
  vis::CameraMotionRejector::Params p;
  p.scale = static_cast<double>(state.range(0)) / 100.0;
  vis::CameraMotionRejector rej(p);
  vis::GlobalMotion motion;
  cv::Mat aligned;
  run(state, false, [&](const cv::Mat& f) { rej.process(f, motion, aligned); });
}
BENCHMARK(BM_CameraMotion)->ArgNames({"scale%"})->Arg(100)->Arg(50)->Unit(benchmark::kMillisecond);

// The fusion default: BGR in, stabilise (full resolution) -> two-frame difference -> open 3x3.
void BM_Pipeline(benchmark::State& state) {
  vis::MotionPipeline::Params p;
  p.mask.open_kernel = 3;
  p.camera.scale = static_cast<double>(state.range(0)) / 100.0;
  p.knn = state.range(1) != 0;
  vis::MotionPipeline pipe(p);
  run(state, true, [&](const cv::Mat& f) { pipe.process(f); });
}
BENCHMARK(BM_Pipeline)
    ->ArgNames({"flow_scale%", "knn"})
    ->Args({100, 0})
    ->Args({50, 0})
    ->Args({50, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
