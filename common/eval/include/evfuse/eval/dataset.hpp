#pragma once
/// @file
/// @brief The evaluator's own view of ground truth and detections: frames of class-labelled
/// boxes in continuous pixel corners, with scores and attributes as text.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "evfuse/core/time.hpp"
#include "evfuse/io/openlabel.hpp"

namespace evfuse::eval {

/// @brief An axis-aligned box by its corners, continuous pixel coordinates (x1 >= x0, y1 >= y0).
struct Box {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
  double area() const { return width() * height(); }
};

/// @brief Intersection over union; 0 when the union is empty (no +1 pixel convention).
double iou(const Box& a, const Box& b);

/// @brief A box of one class; ground truth has score 1.
struct Object {
  std::string cls;
  Box box;
  double score = 1.0;
  std::map<std::string, std::string> attributes;  ///< sensor_id, occlusion, moving, and others
};

/// @brief One frame.
struct Frame {
  std::int64_t index = 0;  ///< The frame key.
  Microseconds t{};        ///< Valid when `timed`.
  bool timed = true;
  std::map<std::string, std::string> properties;  ///< e.g. scenario, flow
  std::vector<Object> objects;
};

/// @brief A whole file: frames in file order.
struct Dataset {
  std::vector<Frame> frames;
};

/// @brief Converts OpenLABEL labels: box centre/size to corners, the class from `type`, the
/// score from the `score` attribute (1 when absent), attributes `sensor_id`, `occlusion`,
/// `moving` ("true"/"false") and every other attribute as text.
Dataset from_labels(const io::LabelFile& labels);

}  // namespace evfuse::eval
