#pragma once
/// @file
/// @brief A simulated detector made from ground truth: misses, box jitter, false positives and
/// scores. It produces prediction files with known, tunable error so that the evaluator's
/// tables and plots can be shown and checked before a real detector exists.

#include <cstdint>

#include "evfuse/core/result.hpp"
#include "evfuse/io/openlabel.hpp"

namespace evfuse::eval {

/// @brief How the ground truth is degraded.
struct PerturbParams {
  double miss_rate = 0.1;        ///< fraction of ground-truth boxes not detected, [0, 1]
  double jitter = 0.08;          ///< std dev of centre and size noise, fraction of the box size
  double false_positives = 0.5;  ///< mean false positives per frame (Poisson), [0, 100]
  double tp_score_min = 0.35, tp_score_max = 1.0;  ///< scores of detections of real objects
  double fp_score_min = 0.0, fp_score_max = 0.75;  ///< scores of false positives
  std::uint32_t seed = 1;
  /// @brief Error naming the field when a value is out of range.
  Status validate() const;
};

/// @brief Turns ground-truth labels into a prediction file (same frames and properties).
class Perturber {
 public:
  explicit Perturber(PerturbParams params);
  /// @brief Each box is kept with probability 1 - miss_rate, jittered and scored; false
  /// positives get the size and class of a random box of the file, at a random place in the
  /// image (metadata image size, else the boxes' extent). Same seed, same output.
  io::LabelFile process(const io::LabelFile& ground_truth) const;

 private:
  PerturbParams p_;
};

}  // namespace evfuse::eval
