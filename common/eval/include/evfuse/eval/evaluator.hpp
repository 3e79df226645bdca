#pragma once
/// @file
/// @brief Detection evaluation on 2-D boxes: greedy matching per frame and class, VOC
/// (all-point) and COCO (101-point, IoU 0.50:0.05:0.95) average precision, precision and
/// recall at a confidence threshold, grouping by frame or object attributes, PR curves and the
/// confidence-threshold ablation.
///
/// Matching, per frame and class: detections by descending score (ties in file order); each
/// takes the still unmatched ground-truth box with the highest IoU >= the threshold (ties: the
/// first in file order); one that takes none is a false positive; ground truth never matched is
/// a false negative. Ground truth that is ignored (lower than `min_height`, centre inside an
/// ignore region, or outside the group being evaluated) is not counted; a detection matched to
/// it is neither TP nor FP, and so is an unmatched detection that is itself ignored. AP ranks
/// all detections of a class by descending score, ties by prediction-file order.

#include <optional>
#include <string>
#include <vector>

#include "evfuse/core/result.hpp"
#include "evfuse/eval/dataset.hpp"

namespace evfuse::eval {

/// @brief The AP definition.
enum class Metric { kVoc, kCoco };

/// @brief One point of a precision-recall curve.
struct PrPoint {
  double recall = 0, precision = 0, score = 0;
};

/// @brief Results of one class.
struct ClassResult {
  std::optional<double> ap;          ///< none without ground truth
  std::optional<double> ap50, ap75;  ///< coco only
  double precision = 0;              ///< at `conf` and `iou`; 0 without detections
  std::optional<double> recall;      ///< at `conf` and `iou`; none without ground truth
  std::size_t gt = 0, det = 0, tp = 0, fp = 0, fn = 0;  ///< at `conf` and `iou`
  std::vector<PrPoint> curve;                           ///< every detection, at `iou`
  std::vector<std::pair<double, double>> ablation;      ///< (threshold, AP of detections >= it)
};

/// @brief Results over one set of frames and objects.
struct Table {
  std::map<std::string, ClassResult> classes;
  std::optional<double> map, map50, map75;  ///< mean over classes with ground truth
  std::vector<std::string> classes_without_gt;
};

/// @brief Everything one evaluation produced.
struct Report {
  Metric metric = Metric::kVoc;
  double iou = 0.5, conf = 0.3;
  Table all;
  std::map<std::string, std::map<std::string, Table>> groups;  ///< key -> value -> table
  std::size_t gt_frames = 0, gt_frames_without_pred = 0, pred_frames_without_gt = 0;
};

/// @brief Evaluator settings.
struct Params {
  Metric metric = Metric::kVoc;
  double iou = 0.5;                        ///< matching threshold for VOC AP, precision, recall
  double conf = 0.3;                       ///< confidence threshold for precision and recall
  std::vector<std::string> by;             ///< group keys (frame properties or object attributes)
  double min_height = 0;                   ///< px; lower boxes are ignored
  std::vector<Box> ignore_regions;         ///< boxes whose centre lies inside are ignored
  std::optional<Microseconds> match_time;  ///< pair frames by time within this, not by index
  std::vector<double> ablation_thresholds = {0.30, 0.35, 0.40, 0.45, 0.50, 0.55, 0.60,
                                             0.65, 0.70, 0.75, 0.80, 0.85, 0.90};
  /// @brief Error naming the field when a value is out of range.
  Status validate() const;
};

/// @brief AP from a ranked list's recall/precision, all-point interpolation (VOC 2010+).
double voc_ap(const std::vector<double>& recall, const std::vector<double>& precision);
/// @brief AP from a ranked list's recall/precision, 101-point interpolation (COCO).
double coco_ap(const std::vector<double>& recall, const std::vector<double>& precision);

/// @brief Evaluates predictions against ground truth.
class Evaluator {
 public:
  explicit Evaluator(Params params);
  /// @brief The report; an error when `match_time` is set and a frame has no timestamp.
  Result<Report> process(const Dataset& gt, const Dataset& pred) const;

 private:
  Params p_;
};

}  // namespace evfuse::eval
