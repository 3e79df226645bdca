#include "evfuse/io/yolo.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace evfuse::io {

namespace {

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

bool parse_number(std::string_view s, double& out) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(out);
}

bool parse_int(std::string_view s, int& out) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

Result<YoloBox> parse_line(std::string_view line, int num_classes, const std::string& where) {
  const auto f = split_fields(line);
  if (f.size() != 5) return Error{where + ": expected 5 fields, got " + std::to_string(f.size())};
  YoloBox b;
  if (!parse_int(f[0], b.class_id) || b.class_id < 0 || b.class_id >= num_classes) {
    return Error{where + ": class '" + std::string(f[0]) + "': expected an integer in [0, " +
                 std::to_string(num_classes) + ")"};
  }
  double* values[] = {&b.x_center, &b.y_center, &b.width, &b.height};
  const char* names[] = {"x_center", "y_center", "width", "height"};
  for (int k = 0; k < 4; ++k) {
    if (!parse_number(f[k + 1], *values[k]) || *values[k] < 0 || *values[k] > 1) {
      return Error{where + ": " + names[k] + " '" + std::string(f[k + 1]) +
                   "': expected a number in [0, 1]"};
    }
  }
  if (b.width <= 0 || b.height <= 0) return Error{where + ": width and height must be > 0"};
  return b;
}

}  // namespace

std::string to_yolo_txt(const std::vector<YoloBox>& boxes) {
  std::string out;
  char line[128];
  for (const YoloBox& b : boxes) {
    std::snprintf(line, sizeof line, "%d %.6f %.6f %.6f %.6f\n", b.class_id, b.x_center, b.y_center,
                  b.width, b.height);
    out += line;
  }
  return out;
}

Result<std::vector<YoloBox>> parse_yolo_txt(std::string_view text, int num_classes,
                                            const std::string& origin) {
  std::vector<YoloBox> boxes;
  std::size_t line_no = 0;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    const std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
    ++line_no;
    if (split_fields(line).empty()) continue;
    auto b = parse_line(line, num_classes, origin + ":" + std::to_string(line_no));
    if (!b) return b.error();
    boxes.push_back(*b);
  }
  return boxes;
}

Result<std::vector<YoloBox>> read_yolo_txt(const std::filesystem::path& path, int num_classes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path.string() + ": cannot open"};
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_yolo_txt(ss.str(), num_classes, path.string());
}

}  // namespace evfuse::io
