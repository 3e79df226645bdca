#include "evfuse/calib/alignment_scorer.hpp"

#include <opencv2/imgproc.hpp>

namespace evfuse::calib {

namespace {
RgbEdgeExtractor::Params without_knn(RgbEdgeExtractor::Params p) {
  p.motion.knn = false;
  return p;
}
}  // namespace

AlignmentScorer::AlignmentScorer(Params params)
    : params_(params), event_edges_(params_.event_edges) {
  params_.rgb_edges = without_knn(params_.rgb_edges);
}

std::optional<AlignmentScore> AlignmentScorer::process(std::span<const TimedFrame> frames,
                                                       std::span<const Event> sorted,
                                                       SensorSize sensor,
                                                       const Mat3& transform) const {
  AlignmentScore s;
  double sum = 0;
  for (std::size_t end = frames.size(); end >= 3 && s.frames < params_.frames; --end) {
    const auto f = score_frame(frames.subspan(end - 3, 3), sorted, sensor, transform, s.points);
    if (!f) continue;
    sum += *f;
    ++s.frames;
  }
  if (s.frames == 0) return std::nullopt;
  s.score = sum / s.frames;
  return s;
}

std::optional<double> AlignmentScorer::score_frame(std::span<const TimedFrame> three,
                                                   std::span<const Event> sorted, SensorSize sensor,
                                                   const Mat3& transform,
                                                   std::size_t& points) const {
  RgbEdgeExtractor rgb(params_.rgb_edges);
  EdgeImage rgb_edges;
  bool ready = false;
  for (const auto& f : three) rgb_edges = rgb.process(f.image, ready);
  if (!ready || rgb_edges.total < params_.min_points) return std::nullopt;
  // The moving edges belong to the middle frame: take the event window before its time.
  const EdgeImage ev = event_edges_.process(sorted, sensor, three[1].t);
  if (ev.points.size() < params_.min_points) return std::nullopt;
  cv::Mat distance;
  cv::distanceTransform(rgb_edges.mask == 0, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  std::vector<cv::Point2f> warped;
  cv::perspectiveTransform(ev.points, warped, cv::Matx33f(transform));
  std::size_t aligned = 0;
  for (const auto& p : warped) {
    const int x = cvRound(p.x), y = cvRound(p.y);
    if (x < 0 || y < 0 || x >= distance.cols || y >= distance.rows) continue;
    if (distance.at<float>(y, x) <= params_.tolerance_px) ++aligned;
  }
  points += warped.size();
  return static_cast<double>(aligned) / static_cast<double>(warped.size());
}

}  // namespace evfuse::calib
