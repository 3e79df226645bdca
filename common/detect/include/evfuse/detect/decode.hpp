#pragma once
/// @file
/// @brief YOLO output decoders, chosen by tensor shape (never by output order), and class-aware
/// NMS.
///
/// Supported layouts (nc = number of classes, N = number of candidates):
/// - kYoloV7Raw: three (or more) raw heads, each 1 x A x H x W x (5 + nc) (YOLOv7 exported
///   without --grid): sigmoid on every value, xy = (2 s - 0.5 + grid) * stride,
///   wh = (2 s)^2 * anchor, stride = net height / H; anchors per head, sorted by stride
///   (YOLOv7 defaults: kYoloV7Anchors).
/// - kDecoded: one 1 x N x (5 + nc) tensor of (cx, cy, w, h, objectness, class scores...) in
///   network pixels (YOLOv7 --grid, YOLOv5).
/// - kYoloV8: one 1 x (4 + nc) x N tensor of (cx, cy, w, h, class scores...) (YOLOv8 / YOLO11,
///   no objectness).
/// Score = objectness x class score (kYoloV8: the class score); a candidate keeps its best class.

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/core/detection.hpp"
#include "evfuse/core/result.hpp"

namespace evfuse::detect {

/// @brief The output layouts evfuse decodes.
enum class Layout { kYoloV7Raw, kDecoded, kYoloV8 };
/// @brief "yolov7_raw", "decoded", "yolov8".
std::string to_string(Layout layout);

/// @brief Anchors of one head, (w, h) pairs in network pixels.
using Anchors = std::vector<cv::Size2f>;
/// @brief YOLOv7's default anchors for strides 8, 16 and 32.
const std::vector<Anchors>& yolov7_default_anchors();

/// @brief One model output: its name and shape.
struct OutputShape {
  std::string name;
  std::vector<int> dims;
};
/// @brief "name 1x3x80x80x12, name2 1x25200x12" (for error messages).
std::string describe(const std::vector<OutputShape>& outputs);

/// @brief How to read a model's outputs, found by plan_layout().
struct LayoutPlan {
  Layout layout = Layout::kDecoded;
  int num_classes = 0;
  cv::Size net;                  ///< Network input size (width, height).
  std::vector<int> order;        ///< kYoloV7Raw: output indices sorted by stride (ascending).
  std::vector<int> strides;      ///< kYoloV7Raw: stride of each head in `order`.
  std::vector<Anchors> anchors;  ///< kYoloV7Raw: anchors of each head in `order`.
  int output = 0;                ///< kDecoded / kYoloV8: the output index used.
};

/// @brief Picks the layout from the output shapes. `anchors` (empty = YOLOv7 defaults) must give
/// one set per raw head with A pairs each. A 1 x N x (4 + nc) tensor is kYoloV8 only when its
/// shape is (4 + nc) x N with 4 + nc < N. Raw heads beside one decoded tensor with the same nc
/// (older YOLOv5 exports) use the decoded tensor. Errors name every output shape found, e.g.
/// "unsupported output layout (outputs: num_dets 1x1, det_boxes 1x100x4, ...): expected ...".
Result<LayoutPlan> plan_layout(const std::vector<OutputShape>& outputs, cv::Size net,
                               const std::vector<Anchors>& anchors = {});

/// @brief A decoded box before NMS, in network pixels.
struct Candidate {
  Box box;  ///< Top-left corner and size, network px.
  float score = 0;
  int class_id = 0;
};

/// @brief Decodes the outputs (in the model's output order, CV_32F) into candidates with
/// score >= conf_threshold, in tensor order (head by head for kYoloV7Raw, in `order`).
std::vector<Candidate> decode(const LayoutPlan& plan, const std::vector<cv::Mat>& outputs,
                              float conf_threshold);

/// @brief Class-aware greedy NMS: per class, boxes by descending score (ties: earlier first)
/// suppress later ones with IoU > iou_threshold. Returns survivors by descending score (ties:
/// lower class id, then earlier candidate), at most `max_detections`. NaN scores are dropped.
std::vector<Candidate> nms(const std::vector<Candidate>& candidates, float iou_threshold,
                           std::size_t max_detections = 300);

}  // namespace evfuse::detect
