#include <algorithm>
#include <chrono>
#include <sstream>

#include <opencv2/core.hpp>

#include "evfuse/calib/dbscan.hpp"
#include "evfuse/detect/backend.hpp"

namespace evfuse::detect {

namespace {

using Clock = std::chrono::steady_clock;

/// @brief Pixel extent of one cluster and its number of cells.
struct Extent {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  int cells = 0;
};

class ClusterBackend final : public Backend {
 public:
  explicit ClusterBackend(const ClusterParams& p)
      : params_(p),
        dbscan_({p.eps, p.min_samples}),
        class_id_(static_cast<std::uint32_t>(p.classes.id(p.class_name).value_or(0))) {
    std::ostringstream os;
    os << "cluster eps=" << p.eps << " min_samples=" << p.min_samples
       << " min_points=" << p.min_points << " downsample=" << p.downsample
       << " threshold=" << p.threshold << " class=" << p.class_name;
    describe_ = os.str();
  }

  std::vector<Detection> detect(const cv::Mat& image) override {
    times_ = {};
    if (image.empty()) return {};
    const auto t0 = Clock::now();
    active_cells(image);
    const auto t1 = Clock::now();
    const calib::Clustering c = dbscan_.process(centres_);
    const auto t2 = Clock::now();
    auto out = boxes(c, image.size());
    times_ = {t1 - t0, t2 - t1, Clock::now() - t2};
    return out;
  }

  const StageTimes& times() const override { return times_; }
  const ClassMap& classes() const override { return params_.classes; }
  std::string describe() const override { return describe_; }

 private:
  /// @brief Fills cells_ (their grid positions) and centres_ (full-image px) of active cells.
  void active_cells(const cv::Mat& image) {
    const int ds = params_.downsample;
    const int gw = (image.cols + ds - 1) / ds;
    const int gh = (image.rows + ds - 1) / ds;
    cv::absdiff(image, cv::Scalar::all(params_.background), diff_);
    cv::compare(diff_.reshape(1), cv::Scalar::all(params_.threshold), mask_, cv::CMP_GE);
    const int values = image.cols * image.channels();
    if (static_cast<int>(column_cell_.size()) != values) {
      column_cell_.resize(static_cast<std::size_t>(values));
      for (int i = 0; i < values; ++i) column_cell_[i] = i / image.channels() / ds;
    }
    grid_.assign(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh), 0);
    for (int y = 0; y < image.rows; ++y) {
      const std::uint8_t* m = mask_.ptr<std::uint8_t>(y);
      std::uint8_t* row = grid_.data() + static_cast<std::size_t>(y / ds) * gw;
      for (int i = 0; i < values; ++i) row[column_cell_[i]] |= m[i];
    }
    cells_.clear();
    centres_.clear();
    for (int cy = 0; cy < gh; ++cy) {
      for (int cx = 0; cx < gw; ++cx) {
        if (grid_[static_cast<std::size_t>(cy) * gw + cx] == 0) continue;
        cells_.emplace_back(cx, cy);
        const float x0 = static_cast<float>(cx * ds);
        const float y0 = static_cast<float>(cy * ds);
        const float x1 = static_cast<float>(std::min((cx + 1) * ds, image.cols));
        const float y1 = static_cast<float>(std::min((cy + 1) * ds, image.rows));
        centres_.emplace_back((x0 + x1) / 2, (y0 + y1) / 2);
      }
    }
  }

  /// @brief One box per cluster that passes min_points and min_size, by descending score.
  std::vector<Detection> boxes(const calib::Clustering& c, cv::Size image) const {
    const int ds = params_.downsample;
    std::vector<Extent> ext(static_cast<std::size_t>(c.count),
                            Extent{image.width, image.height, 0, 0, 0});
    for (std::size_t i = 0; i < cells_.size(); ++i) {
      if (c.labels[i] < 0) continue;
      Extent& e = ext[static_cast<std::size_t>(c.labels[i])];
      e.x0 = std::min(e.x0, cells_[i].x * ds);
      e.y0 = std::min(e.y0, cells_[i].y * ds);
      e.x1 = std::max(e.x1, std::min((cells_[i].x + 1) * ds, image.width));
      e.y1 = std::max(e.y1, std::min((cells_[i].y + 1) * ds, image.height));
      ++e.cells;
    }
    std::vector<Detection> out;
    for (const Extent& e : ext) {
      const auto w = static_cast<float>(e.x1 - e.x0);
      const auto h = static_cast<float>(e.y1 - e.y0);
      if (e.cells < params_.min_points || w < params_.min_size.width ||
          h < params_.min_size.height) {
        continue;
      }
      const float score = std::min(
          1.0f, static_cast<float>(e.cells) / (4.0f * static_cast<float>(params_.min_points)));
      out.push_back({{static_cast<float>(e.x0), static_cast<float>(e.y0), w, h}, score, class_id_});
    }
    std::stable_sort(out.begin(), out.end(),
                     [](const Detection& a, const Detection& b) { return a.score > b.score; });
    return out;
  }

  ClusterParams params_;
  calib::Dbscan dbscan_;
  std::uint32_t class_id_;
  std::string describe_;
  StageTimes times_;
  cv::Mat diff_, mask_;
  std::vector<int> column_cell_;
  std::vector<std::uint8_t> grid_;
  std::vector<cv::Point> cells_;
  std::vector<cv::Point2f> centres_;
};

}  // namespace

config::Issues ClusterParams::validate(const std::string& prefix) const {
  config::Issues issues;
  config::require_range(issues, prefix + ".background", background, 0, 255);
  config::require_range(issues, prefix + ".threshold", threshold, 1, 255);
  config::require_range(issues, prefix + ".downsample", downsample, 1, 64);
  config::require_range(issues, prefix + ".eps_px", eps, 1e-3, 1000);
  config::require_range(issues, prefix + ".min_samples", min_samples, 1, 10000);
  config::require_range(issues, prefix + ".min_points", min_points, 1, 1000000);
  if (!(min_size.width >= 0 && min_size.height >= 0 && min_size.width <= 1e5 &&
        min_size.height <= 1e5)) {
    issues.push_back({prefix + ".min_size", "expected [w, h] in [0, 100000] px"});
  }
  if (classes.names.empty()) {
    issues.push_back({prefix + ".class_map", "expected at least one class"});
  } else if (!classes.id(class_name)) {
    std::string names;
    for (const auto& n : classes.names) names += (names.empty() ? "" : ", ") + n;
    issues.push_back(
        {prefix + ".class_name", "'" + class_name + "' is not in the class map {" + names + "}"});
  }
  return issues;
}

Result<std::unique_ptr<Backend>> make_cluster_backend(const ClusterParams& params) {
  if (auto issues = params.validate("cluster"); !issues.empty()) {
    return Error{"cluster detector: " + issues.front().key + ": " + issues.front().message};
  }
  return std::unique_ptr<Backend>(std::make_unique<ClusterBackend>(params));
}

}  // namespace evfuse::detect
