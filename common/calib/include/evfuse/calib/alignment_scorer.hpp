#pragma once
/// @file
/// @brief Alignment score of a transform on the newest data (drift monitoring): the fraction of
/// event edge points (5 ms before an RGB frame) that, warped into the RGB image, lie within a
/// tolerance of an RGB moving edge, averaged over a few frames.

#include <optional>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/calib/edges.hpp"
#include "evfuse/calib/transform.hpp"
#include "evfuse/core/event.hpp"

namespace evfuse::calib {

/// @brief An RGB frame at event sensor time t.
struct TimedFrame {
  cv::Mat image;  ///< BGR8 or grey
  Microseconds t{0};
};

/// @brief One check's outcome.
struct AlignmentScore {
  double score = 0;        ///< Mean over the scored frames of the aligned fraction, [0, 1].
  int frames = 0;          ///< Frames with enough edge points in both modalities.
  std::size_t points = 0;  ///< Event edge points scored.
};

/// @brief Scores a transform; cheap: a few frames, no KNN model, one distance transform each.
class AlignmentScorer {
 public:
  /// @brief Settings (from the algorithm's edge settings and `monitor:`).
  struct Params {
    EventEdgeExtractor::Params event_edges;
    RgbEdgeExtractor::Params rgb_edges;  ///< KNN is switched off (needs long history).
    double tolerance_px = 2;             ///< RGB px.
    int frames = 4;                      ///< Frames averaged.
    std::size_t min_points = 30;         ///< Fewer edge points: frame not scored.
  };

  /// @brief Builds the scorer (the edge settings must validate).
  explicit AlignmentScorer(Params params);
  /// @brief Scores `transform` on the newest frames (time-ordered; every frame's RGB moving edges
  /// need the two frames around it) with the sorted events covering them. nullopt when no frame
  /// has enough edge points (no traffic).
  std::optional<AlignmentScore> process(std::span<const TimedFrame> frames,
                                        std::span<const Event> sorted, SensorSize sensor,
                                        const Mat3& transform) const;

 private:
  std::optional<double> score_frame(std::span<const TimedFrame> three,
                                    std::span<const Event> sorted, SensorSize sensor,
                                    const Mat3& transform, std::size_t& points) const;

  Params params_;
  EventEdgeExtractor event_edges_;
};

}  // namespace evfuse::calib
