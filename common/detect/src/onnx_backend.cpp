#include <chrono>
#include <cmath>
#include <regex>

#include <opencv2/core/utility.hpp>
#include <opencv2/dnn.hpp>

#include "evfuse/detect/backend.hpp"
#include "evfuse/detect/letterbox.hpp"
#include "onnx_input.hpp"

namespace evfuse::detect {

namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kPrepareHint =
    " (tools/prepare_model.py rewrites the forms OpenCV 4.6 cannot load; export at opset 12)";

/// @brief cv::Exception::what() spans lines and repeats "OpenCV(4.6.0) file:line: error:"; keep
/// the causes on one line.
std::string one_line(const cv::Exception& e) {
  static const std::regex prefix(R"(OpenCV\([^)]*\) \S+:\d+: error: )");
  std::string s = std::regex_replace(e.err.empty() ? e.msg : e.err, prefix, "");
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  s = std::regex_replace(s, std::regex(R"(\s*>\s*)"), " ");
  s = std::regex_replace(s, std::regex(R"(\s+)"), " ");
  const auto first = s.find_first_not_of(' ');
  const auto last = s.find_last_not_of(' ');
  return first == std::string::npos ? "unknown OpenCV error" : s.substr(first, last - first + 1);
}

std::string size_text(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

/// @brief The network size from the model's input and params.input_size.
Result<cv::Size> network_size(const std::filesystem::path& model, const detail::OnnxInput& input,
                              cv::Size wanted) {
  const std::string what =
      model.string() + ": the model's input " + input.name + " " + detail::dims_text(input.dims);
  const auto& d = input.dims;
  if (d.size() != 4 || (d[1] > 0 && d[1] != 3) || (d[0] > 0 && d[0] != 1)) {
    return Error{what + " is not 1x3xHxW"};
  }
  const bool fixed = d[2] > 0 && d[3] > 0;
  if (wanted.width == 0 && wanted.height == 0) {
    if (!fixed) return Error{what + " has a dynamic size: set input_size [w, h]"};
    return cv::Size(static_cast<int>(d[3]), static_cast<int>(d[2]));
  }
  if ((d[3] > 0 && d[3] != wanted.width) || (d[2] > 0 && d[2] != wanted.height)) {
    return Error{what + " does not match input_size " + size_text(wanted) +
                 " (0x0 = the model's size)"};
  }
  return wanted;
}

/// @brief The class map of `p`: its file, `<model stem>.classes.yaml` beside the model, or
/// TUMTraf's; `label` names it in messages.
Result<ClassMap> class_map_of(const OnnxParams& p, std::string& label) {
  std::filesystem::path file = p.class_map;
  if (file.empty()) {
    const auto beside = p.model.parent_path() / (p.model.stem().string() + ".classes.yaml");
    std::error_code ec;
    if (!std::filesystem::exists(beside, ec)) {
      label = "tumtraf (default)";
      return ClassMap::tumtraf();
    }
    file = beside;
  }
  label = file.string();
  return ClassMap::load(file);
}

Result<cv::dnn::Net> read_net(const std::filesystem::path& model) {
  try {
    cv::dnn::Net net = cv::dnn::readNetFromONNX(model.string());
    if (net.empty()) return Error{model.string() + ": OpenCV read an empty network" + kPrepareHint};
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    return net;
  } catch (const cv::Exception& e) {
    return Error{model.string() + ": OpenCV cannot load the model: " + one_line(e) + kPrepareHint};
  }
}

std::vector<OutputShape> shapes_of(const std::vector<std::string>& names,
                                   const std::vector<cv::Mat>& outs) {
  std::vector<OutputShape> shapes;
  for (std::size_t i = 0; i < outs.size(); ++i) {
    OutputShape s{i < names.size() ? names[i] : "output" + std::to_string(i), {}};
    for (int k = 0; k < outs[i].dims; ++k) s.dims.push_back(outs[i].size[k]);
    shapes.push_back(std::move(s));
  }
  return shapes;
}

class OnnxBackend final : public Backend {
 public:
  OnnxBackend(OnnxParams params, const cv::dnn::Net& net, ClassMap classes)
      : params_(std::move(params)), net_(net), classes_(std::move(classes)) {}

  /// @brief Runs the warm-up inference and plans the layout.
  Status init(cv::Size size, const std::string& class_label) {
    const std::string file = params_.model.string();
    names_ = net_.getUnconnectedOutLayersNames();
    try {
      forward(cv::Mat(size, CV_8UC3, cv::Scalar::all(114)), size);
    } catch (const cv::Exception& e) {
      return Error{file + ": OpenCV cannot run the model on a 1x3x" + std::to_string(size.height) +
                   "x" + std::to_string(size.width) + " input: " + one_line(e) + kPrepareHint};
    }
    const auto shapes = shapes_of(names_, outs_);
    for (std::size_t i = 0; i < outs_.size(); ++i) {
      if (outs_[i].type() != CV_32F || !outs_[i].isContinuous()) {
        return Error{file + ": output " + shapes[i].name + " is not a float32 tensor"};
      }
    }
    auto plan = plan_layout(shapes, size, params_.anchors);
    if (!plan) return Error{file + ": " + plan.error().message};
    plan_ = std::move(plan.value());
    if (static_cast<std::size_t>(plan_.num_classes) > classes_.names.size()) {
      return Error{file + ": class map " + class_label + " has " +
                   std::to_string(classes_.names.size()) + " classes, the model outputs " +
                   std::to_string(plan_.num_classes)};
    }
    describe_ = "onnx " + params_.model.filename().string() + " " + to_string(plan_.layout) + " " +
                size_text(size) + " " + std::to_string(plan_.num_classes) + " classes";
    return {};
  }

  std::vector<Detection> detect(const cv::Mat& image) override {
    times_ = {};
    if (image.empty()) return {};
    const LetterboxGeometry g = forward(image, plan_.net, &times_);
    const auto t2 = Clock::now();
    const auto kept = nms(decode(plan_, outs_, params_.conf_threshold), params_.iou_threshold,
                          static_cast<std::size_t>(params_.max_detections));
    std::vector<Detection> out;
    for (const Candidate& c : kept) {
      const Box b = g.to_source(c.box);
      if (b.width > 0 && b.height > 0) {
        out.push_back({b, c.score, static_cast<std::uint32_t>(c.class_id)});
      }
    }
    times_.postprocess = Clock::now() - t2;
    return out;
  }

  const StageTimes& times() const override { return times_; }
  const ClassMap& classes() const override { return classes_; }
  std::string describe() const override { return describe_; }

 private:
  /// @brief Letterbox, setInput, forward into outs_; records the first two stage times.
  LetterboxGeometry forward(const cv::Mat& image, cv::Size net, StageTimes* times = nullptr) {
    const auto t0 = Clock::now();
    const LetterboxGeometry g = letterbox(image, net, blob_, scratch_);
    const auto t1 = Clock::now();
    net_.setInput(blob_);
    net_.forward(outs_, names_);
    if (times != nullptr) {
      times->preprocess = t1 - t0;
      times->inference = Clock::now() - t1;
    }
    return g;
  }

  OnnxParams params_;
  cv::dnn::Net net_;
  ClassMap classes_;
  LayoutPlan plan_;
  std::vector<std::string> names_;
  std::vector<cv::Mat> outs_;
  cv::Mat blob_, scratch_;
  StageTimes times_;
  std::string describe_;
};

}  // namespace

config::Issues OnnxParams::validate(const std::string& prefix) const {
  config::Issues issues;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(model, ec)) {
    issues.push_back({prefix + ".model", "model file not found: '" + model.string() + "'"});
  }
  config::require_range(issues, prefix + ".conf_threshold", conf_threshold, 0.0, 1.0);
  config::require_range(issues, prefix + ".iou_threshold", iou_threshold, 0.0, 1.0);
  config::require_range(issues, prefix + ".threads", threads, 1, 256);
  config::require_range(issues, prefix + ".max_detections", max_detections, 1, 100000);
  const bool from_model = input_size.width == 0 && input_size.height == 0;
  if (!from_model && (input_size.width < 1 || input_size.height < 1 || input_size.width > 8192 ||
                      input_size.height > 8192)) {
    issues.push_back({prefix + ".input_size",
                      "expected [0, 0] (the model's size) or [w, h] in [1, 8192], got [" +
                          std::to_string(input_size.width) + ", " +
                          std::to_string(input_size.height) + "]"});
  }
  for (std::size_t i = 0; i < anchors.size(); ++i) {
    bool ok = !anchors[i].empty();
    for (const auto& a : anchors[i]) {
      ok = ok && std::isfinite(a.width) && std::isfinite(a.height) && a.width > 0 && a.height > 0;
    }
    if (!ok) {
      issues.push_back(
          {prefix + ".anchors", "anchor set " + std::to_string(i) + ": expected (w, h) pairs > 0"});
    }
  }
  return issues;
}

Result<std::unique_ptr<Backend>> make_onnx_backend(const OnnxParams& params) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(params.model, ec)) {
    return Error{params.model.string() + ": model file not found"};
  }
  if (auto issues = params.validate("onnx"); !issues.empty()) {
    return Error{params.model.string() + ": " + issues.front().key + ": " + issues.front().message};
  }
  auto input = detail::read_onnx_input(params.model);
  if (!input) return input.error();
  auto size = network_size(params.model, input.value(), params.input_size);
  if (!size) return size.error();
  std::string label;
  auto classes = class_map_of(params, label);
  if (!classes) return classes.error();
  auto net = read_net(params.model);
  if (!net) return net.error();
  cv::setNumThreads(params.threads);
  auto backend = std::make_unique<OnnxBackend>(params, net.value(), std::move(classes.value()));
  if (Status s = backend->init(size.value(), label); !s) return s.error();
  return std::unique_ptr<Backend>(std::move(backend));
}

}  // namespace evfuse::detect
