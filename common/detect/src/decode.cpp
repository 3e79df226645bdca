#include "evfuse/detect/decode.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

namespace evfuse::detect {

namespace {

/// @brief What one output tensor can be.
struct Kind {
  enum { kRaw, kDecoded, kYoloV8, kOther } type = kOther;
  int num_classes = 0;
};

Kind classify(const std::vector<int>& d) {
  if (d.size() == 5 && d[0] == 1 && d[1] >= 1 && d[2] >= 1 && d[3] >= 1 && d[4] >= 6) {
    return {Kind::kRaw, d[4] - 5};
  }
  if (d.size() != 3 || d[0] != 1) return {};
  if (d[1] >= 5 && d[1] < d[2]) return {Kind::kYoloV8, d[1] - 4};
  if (d[2] >= 6) return {Kind::kDecoded, d[2] - 5};
  return {};
}

std::string dims_text(const std::vector<int>& dims) {
  std::string s;
  for (int d : dims) s += (s.empty() ? "" : "x") + std::to_string(d);
  return s.empty() ? "scalar" : s;
}

Error unsupported(const std::vector<OutputShape>& outputs, const std::string& why) {
  return Error{"unsupported output layout (outputs: " + describe(outputs) + ")" +
               (why.empty() ? "" : ": " + why) +
               ": expected three raw heads 1xAxHxWx(5+nc), one 1xNx(5+nc) or one 1x(4+nc)xN"};
}

/// @brief Raw heads sorted by stride, with their anchors.
Result<LayoutPlan> plan_raw(const std::vector<OutputShape>& outputs, LayoutPlan plan,
                            const std::vector<Anchors>& anchors) {
  const auto& sets = anchors.empty() ? yolov7_default_anchors() : anchors;
  plan.layout = Layout::kYoloV7Raw;
  plan.order.resize(outputs.size());
  std::iota(plan.order.begin(), plan.order.end(), 0);
  std::stable_sort(plan.order.begin(), plan.order.end(),
                   [&](int a, int b) { return outputs[a].dims[2] > outputs[b].dims[2]; });
  for (int i : plan.order) {
    const auto& d = outputs[i].dims;
    const int stride = plan.net.height / d[2];
    if (plan.net.height % d[2] != 0 || d[3] * stride != plan.net.width) {
      return unsupported(outputs, "head " + outputs[i].name + " is not a " +
                                      std::to_string(plan.net.width) + "x" +
                                      std::to_string(plan.net.height) + " network's grid");
    }
    if (!plan.strides.empty() && plan.strides.back() == stride) {
      return unsupported(outputs, "two heads with stride " + std::to_string(stride));
    }
    plan.strides.push_back(stride);
  }
  if (sets.size() != plan.order.size()) {
    return Error{"the model has " + std::to_string(plan.order.size()) + " raw heads (" +
                 describe(outputs) + ") but " + std::to_string(sets.size()) +
                 " anchor sets are given"};
  }
  for (std::size_t k = 0; k < sets.size(); ++k) {
    const auto& out = outputs[plan.order[k]];
    if (static_cast<int>(sets[k].size()) != out.dims[1]) {
      return Error{"head " + out.name + " " + dims_text(out.dims) + " (stride " +
                   std::to_string(plan.strides[k]) + ") has " + std::to_string(out.dims[1]) +
                   " anchors but anchor set " + std::to_string(k) + " has " +
                   std::to_string(sets[k].size())};
    }
  }
  plan.anchors = sets;
  return plan;
}

float sigmoid(float v) { return 1.0f / (1.0f + std::exp(-v)); }

/// @brief Index and value of the largest of `n` values `stride` apart (first one on ties).
std::pair<int, float> best_of(const float* p, int n, std::size_t stride) {
  int best = 0;
  float value = p[0];
  for (int c = 1; c < n; ++c) {
    const float v = p[static_cast<std::size_t>(c) * stride];
    if (v > value) {
      value = v;
      best = c;
    }
  }
  return {best, value};
}

Candidate make(float cx, float cy, float w, float h, float score, int class_id) {
  return {{cx - w / 2, cy - h / 2, w, h}, score, class_id};
}

void decode_raw(const LayoutPlan& plan, const std::vector<cv::Mat>& outputs, float conf,
                std::vector<Candidate>& out) {
  const int nc = plan.num_classes;
  for (std::size_t k = 0; k < plan.order.size(); ++k) {
    const cv::Mat& m = outputs[plan.order[k]];
    const int na = m.size[1], gh = m.size[2], gw = m.size[3];
    const float s = static_cast<float>(plan.strides[k]);
    const float* p = m.ptr<float>();
    for (int a = 0; a < na; ++a) {
      const cv::Size2f anchor = plan.anchors[k][a];
      for (int y = 0; y < gh; ++y) {
        for (int x = 0; x < gw; ++x, p += 5 + nc) {
          const float obj = sigmoid(p[4]);
          if (!(obj >= conf)) continue;
          const auto [cls, logit] = best_of(p + 5, nc, 1);
          const float score = obj * sigmoid(logit);
          if (!(score >= conf)) continue;
          const float bw = 2 * sigmoid(p[2]), bh = 2 * sigmoid(p[3]);
          out.push_back(make((2 * sigmoid(p[0]) - 0.5f + static_cast<float>(x)) * s,
                             (2 * sigmoid(p[1]) - 0.5f + static_cast<float>(y)) * s,
                             bw * bw * anchor.width, bh * bh * anchor.height, score, cls));
        }
      }
    }
  }
}

void decode_rows(const cv::Mat& m, int nc, float conf, std::vector<Candidate>& out) {
  const int n = m.size[1];
  const float* p = m.ptr<float>();
  for (int i = 0; i < n; ++i, p += 5 + nc) {
    if (!(p[4] >= conf)) continue;
    const auto [cls, value] = best_of(p + 5, nc, 1);
    const float score = p[4] * value;
    if (score >= conf) out.push_back(make(p[0], p[1], p[2], p[3], score, cls));
  }
}

void decode_v8(const cv::Mat& m, int nc, float conf, std::vector<Candidate>& out) {
  const auto n = static_cast<std::size_t>(m.size[2]);
  const float* p = m.ptr<float>();
  for (std::size_t i = 0; i < n; ++i) {
    const auto [cls, score] = best_of(p + 4 * n + i, nc, n);
    if (score >= conf) out.push_back(make(p[i], p[n + i], p[2 * n + i], p[3 * n + i], score, cls));
  }
}

float iou(const Box& a, const Box& b) {
  const float w = std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x);
  const float h = std::min(a.y + a.height, b.y + b.height) - std::max(a.y, b.y);
  if (w <= 0 || h <= 0) return 0;
  const float inter = w * h;
  const float uni = a.width * a.height + b.width * b.height - inter;
  return uni > 0 ? inter / uni : 0;
}

}  // namespace

std::string to_string(Layout layout) {
  switch (layout) {
    case Layout::kYoloV7Raw:
      return "yolov7_raw";
    case Layout::kDecoded:
      return "decoded";
    case Layout::kYoloV8:
      return "yolov8";
  }
  return "?";
}

const std::vector<Anchors>& yolov7_default_anchors() {
  static const std::vector<Anchors> anchors{{{12, 16}, {19, 36}, {40, 28}},
                                            {{36, 75}, {76, 55}, {72, 146}},
                                            {{142, 110}, {192, 243}, {459, 401}}};
  return anchors;
}

std::string describe(const std::vector<OutputShape>& outputs) {
  std::string s;
  for (const auto& o : outputs) s += (s.empty() ? "" : ", ") + o.name + " " + dims_text(o.dims);
  return s;
}

Result<LayoutPlan> plan_layout(const std::vector<OutputShape>& outputs, cv::Size net,
                               const std::vector<Anchors>& anchors) {
  LayoutPlan plan;
  plan.net = net;
  std::vector<int> raw, single;
  std::optional<int> nc;
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const Kind k = classify(outputs[i].dims);
    if (k.type == Kind::kOther) return unsupported(outputs, "");
    if (nc && *nc != k.num_classes) return unsupported(outputs, "inconsistent class counts");
    nc = k.num_classes;
    (k.type == Kind::kRaw ? raw : single).push_back(static_cast<int>(i));
  }
  if (!nc || single.size() > 1 || (single.empty() && raw.size() < 2)) {
    return unsupported(outputs, "");
  }
  plan.num_classes = *nc;
  if (single.empty()) return plan_raw(outputs, plan, anchors);
  // YOLOv5 exports may add the raw heads beside the decoded tensor: use the decoded one.
  plan.output = single.front();
  plan.layout = classify(outputs[plan.output].dims).type == Kind::kYoloV8 ? Layout::kYoloV8
                                                                          : Layout::kDecoded;
  return plan;
}

std::vector<Candidate> decode(const LayoutPlan& plan, const std::vector<cv::Mat>& outputs,
                              float conf_threshold) {
  std::vector<Candidate> out;
  switch (plan.layout) {
    case Layout::kYoloV7Raw:
      decode_raw(plan, outputs, conf_threshold, out);
      break;
    case Layout::kDecoded:
      decode_rows(outputs[plan.output], plan.num_classes, conf_threshold, out);
      break;
    case Layout::kYoloV8:
      decode_v8(outputs[plan.output], plan.num_classes, conf_threshold, out);
      break;
  }
  return out;
}

std::vector<Candidate> nms(const std::vector<Candidate>& candidates, float iou_threshold,
                           std::size_t max_detections) {
  std::vector<std::size_t> order;
  order.reserve(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (!std::isnan(candidates[i].score)) order.push_back(i);
  }
  // Descending score, ties: lower class id, then earlier candidate (the survivors' order too).
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const Candidate& ca = candidates[a];
    const Candidate& cb = candidates[b];
    return ca.score != cb.score ? ca.score > cb.score : ca.class_id < cb.class_id;
  });
  std::vector<std::size_t> kept;
  std::vector<Candidate> out;
  for (std::size_t i : order) {
    if (out.size() >= max_detections) break;
    const Candidate& c = candidates[i];
    const bool suppressed = std::any_of(kept.begin(), kept.end(), [&](std::size_t k) {
      return candidates[k].class_id == c.class_id && iou(candidates[k].box, c.box) > iou_threshold;
    });
    if (suppressed) continue;
    kept.push_back(i);
    out.push_back(c);
  }
  return out;
}

}  // namespace evfuse::detect
