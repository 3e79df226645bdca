#pragma once
/// @file
/// @brief YOLO txt labels (the layout Darknet, YOLOv5/v7/v8 trainers read): one text file per
/// image, one line per object `class x_center y_center width height`, the four numbers
/// normalised by the image width / height to [0, 1]; a class map file lists the class names,
/// one per line, in id order.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "evfuse/core/result.hpp"

namespace evfuse::io {

/// @brief One line of a YOLO label file.
struct YoloBox {
  int class_id = 0;
  double x_center = 0;  ///< Normalised by the image width.
  double y_center = 0;  ///< Normalised by the image height.
  double width = 0;
  double height = 0;
  friend bool operator==(const YoloBox&, const YoloBox&) = default;
};

/// @brief The file's text: one line per box, numbers with 6 decimals, "\n" after each line.
std::string to_yolo_txt(const std::vector<YoloBox>& boxes);

/// @brief Parses a label file's text. Accepted: empty lines and trailing spaces; required per
/// line: exactly 5 fields, an integer class in [0, num_classes), four finite numbers in [0, 1]
/// with width and height > 0. Errors name the line: "labels/x.txt:3: expected 5 fields, got 4".
Result<std::vector<YoloBox>> parse_yolo_txt(std::string_view text, int num_classes,
                                            const std::string& origin = "yolo");

/// @brief Reads and parses a label file (see parse_yolo_txt()).
Result<std::vector<YoloBox>> read_yolo_txt(const std::filesystem::path& path, int num_classes);

}  // namespace evfuse::io
