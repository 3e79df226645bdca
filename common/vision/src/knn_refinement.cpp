#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include "evfuse/vision/motion.hpp"
#include "params_util.hpp"

namespace evfuse::vision {

config::Issues KnnRefinement::Params::validate() const {
  config::Issues issues;
  config::require_range(issues, "knn.history", history, 1, 1'000'000);
  config::require_positive(issues, "knn.dist2_threshold", dist2_threshold);
  if (learning_rate != -1.0) {
    config::require_range(issues, "knn.learning_rate", learning_rate, 0.0, 1.0);
  }
  config::require_positive(issues, "knn.scale", scale);
  config::require_range(issues, "knn.scale", scale, 0.0, 1.0);
  return issues;
}

KnnRefinement::KnnRefinement(const Params& params) : params_(params) {
  detail::throw_if_invalid(params_.validate());
  reset();
}

KnnRefinement::~KnnRefinement() = default;
KnnRefinement::KnnRefinement(KnnRefinement&&) noexcept = default;
KnnRefinement& KnnRefinement::operator=(KnnRefinement&&) noexcept = default;

void KnnRefinement::reset() {
  model_ = cv::createBackgroundSubtractorKNN(params_.history, params_.dist2_threshold,
                                             params_.detect_shadows);
}

void KnnRefinement::update(const cv::Mat& frame, cv::Mat& foreground) {
  if (params_.scale >= 1.0) {
    model_->apply(frame, foreground, params_.learning_rate);
  } else {
    cv::resize(frame, small_, cv::Size(), params_.scale, params_.scale, cv::INTER_AREA);
    model_->apply(small_, small_fg_, params_.learning_rate);
    cv::resize(small_fg_, foreground, frame.size(), 0, 0, cv::INTER_NEAREST);
  }
  if (params_.detect_shadows) {
    // Shadows are labelled 127: they are not motion.
    cv::threshold(foreground, foreground, 200, 255, cv::THRESH_BINARY);
  }
}

void KnnRefinement::process(const cv::Mat& frame, const cv::Mat& mask, cv::Mat& refined) {
  update(frame, foreground_);
  cv::bitwise_and(mask, foreground_, refined);
}

}  // namespace evfuse::vision
