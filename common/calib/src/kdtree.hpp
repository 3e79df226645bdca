#pragma once
/// @file
/// @brief Internal 2-D k-d tree over cv::Point2f (nanoflann 1.4): radius and nearest queries.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include <nanoflann.hpp>
#include <opencv2/core.hpp>

namespace evfuse::calib::detail {

/// @brief The nanoflann dataset adaptor: a view of a point vector.
struct PointCloud2f {
  const std::vector<cv::Point2f>* pts = nullptr;
  std::size_t kdtree_get_point_count() const { return pts->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const {
    return dim == 0 ? (*pts)[i].x : (*pts)[i].y;
  }
  template <class B>
  bool kdtree_get_bbox(B& /*bb*/) const {
    return false;
  }
};

/// @brief A static k-d tree; the points must outlive it and not change.
class KdTree2f {
 public:
  using Index =
      nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointCloud2f>,
                                          PointCloud2f, 2, std::uint32_t>;

  explicit KdTree2f(const std::vector<cv::Point2f>& pts) : cloud_{&pts} {
    index_ = std::make_unique<Index>(2, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    index_->buildIndex();
  }

  /// @brief Indices of the points within `radius` of `q` (itself included), unsorted.
  void radius(cv::Point2f q, float radius,
              std::vector<std::pair<std::uint32_t, float>>& out) const {
    out.clear();
    const float p[2] = {q.x, q.y};
    index_->radiusSearch(p, radius * radius, out, nanoflann::SearchParams(32, 0.f, false));
  }

  /// @brief The nearest point to `q`: (index, squared distance); index -1 when empty.
  std::pair<int, float> nearest(cv::Point2f q) const {
    if (cloud_.pts->empty()) return {-1, 0.f};
    const float p[2] = {q.x, q.y};
    std::uint32_t idx = 0;
    float d2 = 0;
    index_->knnSearch(p, 1, &idx, &d2);
    return {static_cast<int>(idx), d2};
  }

 private:
  PointCloud2f cloud_;
  std::unique_ptr<Index> index_;
};

}  // namespace evfuse::calib::detail
