#include <utility>

#include <opencv2/imgproc.hpp>

#include "evfuse/vision/motion.hpp"
#include "params_util.hpp"

namespace evfuse::vision {

namespace {

// Zeroes `mask` outside `region`.
void clear_outside(cv::Mat& mask, const cv::Rect& region) {
  const cv::Rect full(cv::Point(0, 0), mask.size());
  if ((region & full) == full) return;
  const cv::Rect r = region & full;
  if (r.empty()) {
    mask.setTo(0);
    return;
  }
  if (r.y > 0) mask.rowRange(0, r.y).setTo(0);
  if (r.br().y < mask.rows) mask.rowRange(r.br().y, mask.rows).setTo(0);
  if (r.x > 0) mask(cv::Rect(0, r.y, r.x, r.height)).setTo(0);
  if (r.br().x < mask.cols) mask(cv::Rect(r.br().x, r.y, mask.cols - r.br().x, r.height)).setTo(0);
}

double fraction(const cv::Mat& mask) {
  return mask.empty()
             ? 0.0
             : static_cast<double>(cv::countNonZero(mask)) / static_cast<double>(mask.total());
}

}  // namespace

config::Issues MotionPipeline::Params::validate() const {
  config::Issues issues = mask.validate("motion.mask");
  auto append = [&issues](config::Issues more, const std::string& prefix) {
    for (auto& i : more) issues.push_back({prefix + i.key, std::move(i.message)});
  };
  if (stabilise) append(camera.validate(), "motion.");
  if (knn) append(knn_params.validate(), "motion.");
  if (gate_by_tracks) {
    if (!stabilise) {
      issues.push_back({"motion.gate_by_tracks",
                        "needs motion.stabilise (the tracks come from "
                        "camera-motion rejection)"});
    }
    config::require_range(issues, "motion.gate_radius_px", gate_radius_px, 0, 200);
  }
  return issues;
}

MotionPipeline::MotionPipeline(const Params& params)
    : params_((detail::throw_if_invalid(params.validate()), params)),
      three_(params.mask),
      camera_(params.camera) {
  if (params_.knn) knn_ = std::make_unique<KnnRefinement>(params_.knn_params);
}

void MotionPipeline::reset() {
  frames_ = 0;
  camera_.reset();
  if (knn_) knn_->reset();
  result_ = MotionResult{};
}

void MotionPipeline::gate(const std::vector<cv::Point2f>& points) {
  cv::Mat& mask = result_.mask;
  const int n = cv::connectedComponents(mask, labels_, 8, CV_32S);
  keep_.assign(static_cast<std::size_t>(n), 0);
  const int r = params_.gate_radius_px;
  for (const cv::Point2f& p : points) {
    const int cx = cvRound(p.x);
    const int cy = cvRound(p.y);
    const int y0 = std::max(0, cy - r);
    const int y1 = std::min(mask.rows - 1, cy + r);
    const int x0 = std::max(0, cx - r);
    const int x1 = std::min(mask.cols - 1, cx + r);
    for (int y = y0; y <= y1; ++y) {
      const int* row = labels_.ptr<int>(y);
      for (int x = x0; x <= x1; ++x) keep_[static_cast<std::size_t>(row[x])] = 1;
    }
  }
  keep_[0] = 0;  // background
  for (int y = 0; y < mask.rows; ++y) {
    const int* lab = labels_.ptr<int>(y);
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) m[x] = keep_[static_cast<std::size_t>(lab[x])] ? 255 : 0;
  }
}

const MotionResult& MotionPipeline::process(const cv::Mat& frame) {
  prefilter(params_.mask, frame, current_, scratch_);
  if (frames_ > 0 && previous_.size() != current_.size()) {
    frames_ = 0;
    camera_.reset();
  }
  MotionDiagnostics& diag = result_.diagnostics;
  diag = MotionDiagnostics{};
  diag.camera.valid_region = cv::Rect(cv::Point(0, 0), current_.size());
  const bool three = params_.difference == Difference::kThreeFrame;

  const cv::Mat* prev = &previous_;
  if (params_.stabilise) {
    camera_.process(current_, diag.camera, aligned_);
    prev = &aligned_;
  }

  result_.ready = false;
  if (frames_ >= 1) {
    if (three) std::swap(binary_, binary_prev_);
    cv::Mat& target = three ? binary_ : result_.difference;
    binary_difference(current_, *prev, params_.mask.threshold, target);
    clear_outside(target, diag.camera.valid_region);
    if (!three) {
      clean_mask(params_.mask, result_.difference);
      result_.ready = true;
    } else if (frames_ >= 2) {
      const cv::Mat* older = &binary_prev_;
      if (diag.camera.compensated) {
        cv::warpAffine(binary_prev_, binary_prev_aligned_, cv::Mat(diag.camera.transform),
                       binary_prev_.size(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
        older = &binary_prev_aligned_;
      }
      three_.combine(binary_, *older, result_.difference);
      result_.ready = true;
    }
  }

  if (result_.ready) {
    if (knn_) {
      knn_->process(current_, result_.difference, result_.mask);
    } else {
      result_.difference.copyTo(result_.mask);
    }
    if (params_.gate_by_tracks) gate(diag.camera.moving_points);
    diag.difference_fraction = fraction(result_.difference);
    diag.moving_fraction = fraction(result_.mask);
  } else {
    if (knn_) knn_->update(current_, scratch_);
    result_.difference.create(current_.size(), CV_8UC1);
    result_.difference.setTo(0);
    result_.difference.copyTo(result_.mask);
  }

  std::swap(current_, previous_);
  if (frames_ < 2) ++frames_;
  return result_;
}

}  // namespace evfuse::vision
