#pragma once
/// @file
/// @brief The `WxH` form of image-size options (`--rgb-size 960x600`), shared by the commands.

#include <regex>
#include <string>

#include <opencv2/core.hpp>

namespace evfuse::cli {

/// @brief Parses "WxH" (1 to 5 digits each) into `out`; false (out untouched) otherwise.
inline bool parse_size(const std::string& text, cv::Size& out) {
  std::smatch m;
  static const std::regex re("^([0-9]{1,5})x([0-9]{1,5})$");
  if (!std::regex_match(text, m, re)) return false;
  out = {std::stoi(m[1]), std::stoi(m[2])};
  return true;
}

}  // namespace evfuse::cli
