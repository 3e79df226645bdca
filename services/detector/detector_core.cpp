#include "detector_core.hpp"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <exception>
#include <filesystem>

#include "evfuse/core/stats.hpp"

namespace evfuse::detector {

namespace {

/// @brief The health-detail token of a backend: the model's file name (the first ".onnx" word of
/// its description), else its first word ("cluster"); '=' replaced.
std::string model_token(const detect::Backend& b) {
  const std::string d = b.describe();
  std::string token = d.substr(0, d.find(' '));
  for (std::size_t start = 0; start < d.size();) {
    const std::size_t end = std::min(d.find(' ', start), d.size());
    const std::string word = d.substr(start, end - start);
    if (word.size() > 5 && word.ends_with(".onnx")) {
      token = std::filesystem::path(word).filename().string();
      break;
    }
    start = end + 1;
  }
  for (char& c : token) {
    if (c == ' ' || c == '=') c = '_';
  }
  return token.empty() ? "unknown" : token;
}

}  // namespace

void DetectorCore::Window::add(double ms) {
  if (values_.size() < size_) {
    values_.push_back(ms);
  } else {
    values_[next_] = ms;
    next_ = (next_ + 1) % size_;
  }
  sum_ += ms;
  ++count_;
}

StageStats DetectorCore::Window::stats() const {
  StageStats s;
  if (count_ == 0) return s;
  std::vector<double> v = values_;
  s.p50_ms = quantile(v, 0.5);
  s.p99_ms = quantile(v, 0.99);
  s.mean_ms = sum_ / static_cast<double>(count_);
  return s;
}

DetectorCore::DetectorCore(std::unique_ptr<detect::Backend> backend, std::uint32_t source,
                           std::size_t window)
    : backend_(std::move(backend)),
      source_(source),
      model_(model_token(*backend_)),
      inference_(std::max<std::size_t>(window, 1)),
      letterbox_(std::max<std::size_t>(window, 1)),
      decode_(std::max<std::size_t>(window, 1)) {}

TakeResult DetectorCore::take_newest(FrameBatch& batch, cv::Mat& frame) {
  TakeResult r;
  if (batch.size() == 0) return r;
  const std::size_t last = batch.size() - 1;
  for (std::size_t i = 0; i < last; ++i) {
    const std::uint64_t seq = batch.header(i).seq;
    if (!batch.still_valid(i)) {
      ++r.overwritten;
      continue;
    }
    r.sequence.push_back(seq);
    ++r.stale;
  }
  const FrameHeader newest = batch.header(last);
  const bool usable = batch.copy(last, frame);
  if (!batch.still_valid(last)) {
    ++r.overwritten;
  } else {
    r.sequence.push_back(newest.seq);
    r.rejected = !usable;
    if (usable) r.frame = newest;
  }
  counts_.received += r.sequence.size();
  counts_.stale += r.stale;
  counts_.overwritten += r.overwritten;
  counts_.rejected += r.rejected ? 1 : 0;
  return r;
}

Result<DetectionResult> DetectorCore::detect(const cv::Mat& image, const FrameHeader& header) {
  DetectionResult list{header, source_, {}};
  try {
    list.detections = backend_->detect(image);
  } catch (const std::exception& e) {
    ++counts_.errors;
    return Error{"detection failed on image seq " + std::to_string(header.seq) + ": " + e.what()};
  }
  const detect::StageTimes& t = backend_->times();
  letterbox_.add(t.preprocess.count());
  inference_.add(t.inference.count());
  decode_.add(t.postprocess.count());
  if (list.detections.size() > kMaxDetections) {
    counts_.truncated += list.detections.size() - kMaxDetections;
    list.detections.resize(kMaxDetections);
  }
  ++counts_.processed;
  counts_.detections += list.detections.size();
  return list;
}

std::string DetectorCore::health_detail() const {
  const StageStats inf = inference();
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "frames=%" PRIu64
                " inference_p50_ms=%.3f inference_p99_ms=%.3f "
                "letterbox_p50_ms=%.3f decode_p50_ms=%.3f detections=%" PRIu64 " stale=%" PRIu64
                " model=%s",
                counts_.processed, inf.p50_ms, inf.p99_ms, letterbox().p50_ms, decode().p50_ms,
                counts_.detections, counts_.stale, model_.c_str());
  std::string d = buf;
  if (d.size() > 255) d.resize(255);
  return d;
}

}  // namespace evfuse::detector
