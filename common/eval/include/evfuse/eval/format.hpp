#pragma once
/// @file
/// @brief Reports of `evfuse eval`: JSON (numbers at full precision) and the paper-style
/// Markdown tables.

#include <string>
#include <utility>
#include <vector>

#include "evfuse/eval/evaluator.hpp"

namespace evfuse::eval {

/// @brief A named report (one prediction file of a comparison).
using NamedReport = std::pair<std::string, Report>;

/// @brief One report as JSON: {"metric", "iou", "conf", "classes": {NAME: {"ap", ["ap50",
/// "ap75"], "precision", "recall", "gt", "det", "tp", "fp", "fn"}}, "map", ["map50", "map75"],
/// "classes_without_gt", "gt_frames", "gt_frames_without_pred", "pred_frames_without_gt",
/// "groups": {KEY: {VALUE: {"classes", "map", ...}}}}; missing values are null. Several
/// reports: {"metric", "iou", "conf", "methods": {NAME: <one report>}}.
std::string to_json(const std::vector<NamedReport>& reports);

/// @brief Markdown: one table for all frames, then one per group value; rows are classes and
/// mAP, columns AP / P / R for each method, values in percent with one decimal.
std::string to_markdown(const std::vector<NamedReport>& reports);

}  // namespace evfuse::eval
