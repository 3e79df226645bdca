#pragma once
/// @file
/// @brief Models for the detector tests: ONNX graphs written at test time by
/// tools/make_bench_graph.py (Debian python3-onnx + numpy under /usr/bin/python3), and the
/// letterbox geometry the expected boxes are computed with.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "helpers.hpp"

namespace evfuse::it {

inline const std::string kPython = "/usr/bin/python3";
inline const std::string kGraphScript = EVFUSE_SOURCE_DIR "/tools/make_bench_graph.py";

/// @brief True when /usr/bin/python3 can import onnx and numpy (else the tests fail, naming it).
inline bool python_has_onnx() {
  static const bool ok = [] {
    auto p = Subprocess::start({kPython, "-c", "import onnx, numpy"});
    return p.ok() && p.value().wait(std::chrono::milliseconds(60000)) == 0;
  }();
  return ok;
}
inline const std::string kNeedOnnx = "needs python3-onnx and python3-numpy for /usr/bin/python3";

/// @brief Writes `dir/name.onnx` (and `dir/name.classes.yaml`) with make_bench_graph.py.
inline std::filesystem::path make_graph(const std::filesystem::path& dir, const std::string& name,
                                        const std::vector<std::string>& args) {
  const std::filesystem::path out = dir / (name + ".onnx");
  std::vector<std::string> argv{kPython, kGraphScript, out.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  auto p = start(argv);
  const auto code = p.wait(std::chrono::milliseconds(120000));
  EXPECT_EQ(code, 0) << p.err();
  return out;
}

/// @brief A box in network pixels as the fixed_boxes graph emits it.
struct NetBox {
  double cx, cy, w, h;
  int class_id;
  double score;
};

/// @brief YOLOv7's letterbox of a `src` image into a square `net` input, inverted: a network box
/// back to source pixels, clipped to the image, as OpenLABEL's [x_center, y_center, w, h].
inline std::vector<double> to_source(const NetBox& b, int src_w, int src_h, int net) {
  const double r = std::min(static_cast<double>(net) / src_w, static_cast<double>(net) / src_h);
  const double rw = std::round(src_w * r), rh = std::round(src_h * r);
  const double left = std::round((net - rw) / 2 - 0.1), top = std::round((net - rh) / 2 - 0.1);
  const auto cx = [&](double x) { return std::clamp((x - left) / r, 0.0, double(src_w)); };
  const auto cy = [&](double y) { return std::clamp((y - top) / r, 0.0, double(src_h)); };
  const double x1 = cx(b.cx - b.w / 2), x2 = cx(b.cx + b.w / 2);
  const double y1 = cy(b.cy - b.h / 2), y2 = cy(b.cy + b.h / 2);
  return {(x1 + x2) / 2, (y1 + y2) / 2, x2 - x1, y2 - y1};
}

/// @brief `--boxes` of make_bench_graph.py.
inline std::string boxes_arg(const std::vector<NetBox>& boxes) {
  std::string s;
  for (const NetBox& b : boxes) {
    s += std::to_string(b.cx) + "," + std::to_string(b.cy) + "," + std::to_string(b.w) + "," +
         std::to_string(b.h) + "," + std::to_string(b.class_id) + "," + std::to_string(b.score) +
         ";";
  }
  return s;
}

}  // namespace evfuse::it
