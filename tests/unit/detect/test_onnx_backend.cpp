#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/dnn.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "candidates.hpp"
#include "evfuse/detect/backend.hpp"
#include "temp_dir.hpp"

namespace evfuse::detect {
namespace {

namespace fs = std::filesystem;

/// @brief A graph written by make_graphs.py (ctest fixture detect.make_graphs).
fs::path graph(const std::string& name) {
  fs::path p = fs::path(EVFUSE_DETECT_GRAPHS) / name;
  if (!fs::exists(p)) {
    ADD_FAILURE() << p << " missing: run the ctest fixture detect.make_graphs (needs "
                  << "/usr/bin/python3 with python3-onnx: apt-get install python3-onnx)";
  }
  return p;
}

/// @brief A 100 x 60 crop of a real photo (opencv-doc): r = 0.64, 13 rows of padding on top.
cv::Mat photo() {
  const cv::Mat img = cv::imread(EVFUSE_OPENCV_SAMPLES_DIR "/baboon.jpg");
  if (img.empty()) {
    ADD_FAILURE() << EVFUSE_OPENCV_SAMPLES_DIR "/baboon.jpg missing: apt-get install opencv-doc";
    return cv::Mat(60, 100, CV_8UC3, cv::Scalar(90, 120, 150));
  }
  return img(cv::Rect(200, 150, 100, 60));  // not continuous: a view into the photo
}

Result<std::unique_ptr<Backend>> make(const fs::path& model, OnnxParams p = {}) {
  p.model = model;
  return make_onnx_backend(p);
}

std::string error_of(const Result<std::unique_ptr<Backend>>& b) {
  EXPECT_FALSE(b.ok());
  return b.ok() ? "" : b.error().message;
}

void expect_detection(const Detection& d, const Box& box, float score, std::uint32_t cls) {
  EXPECT_NEAR(d.box.x, box.x, 1e-4);
  EXPECT_NEAR(d.box.y, box.y, 1e-4);
  EXPECT_NEAR(d.box.width, box.width, 1e-4);
  EXPECT_NEAR(d.box.height, box.height, 1e-4);
  EXPECT_NEAR(d.score, score, 1e-5);
  EXPECT_EQ(d.class_id, cls);
}

/// @brief After NMS (#2 suppressed by #1) and mapping to the 100 x 60 source ((x - 0) / 0.64,
/// (y - 13) / 0.64, clipped); #7 lies in the top padding and is dropped.
void expect_photo_detections(const std::vector<Detection>& d, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(d.size(), 4u);
  expect_detection(d[0], {55.46875f, 2.5390625f, 14.0625f, 29.296875f}, 0.81f, 0);  // #4
  expect_detection(d[1], {53.90625f, 0, 29.6875f, 39.0625f}, 0.6f, 2);              // #1
  expect_detection(d[2], {57.03125f, 0, 29.6875f, 39.0625f}, 0.54f, 0);             // #3
  expect_detection(d[3], {0, 0, 52.734375f, 26.171875f}, 0.4f, 1);                  // #5
}

TEST(OnnxBackend, EveryLayoutGivesTheHandComputedBoxes) {
  const cv::Mat image = photo();
  const std::pair<const char*, const char*> graphs[] = {{"v7_raw.onnx", "yolov7_raw"},
                                                        {"v7_raw_shuffled.onnx", "yolov7_raw"},
                                                        {"decoded.onnx", "decoded"},
                                                        {"v8.onnx", "yolov8"},
                                                        {"grid_prepared.onnx", "decoded"}};
  for (const auto& [name, layout] : graphs) {
    auto b = make(graph(name));
    ASSERT_TRUE(b) << b.error().message;
    Backend& backend = *b.value();
    EXPECT_EQ(backend.describe(), std::string("onnx ") + name + " " + layout + " 64x64 3 classes");
    EXPECT_EQ(backend.classes().names, ClassMap::tumtraf().names);
    expect_photo_detections(backend.detect(image), name);
    EXPECT_GT(backend.times().inference.count(), 0.0);
    EXPECT_GT(backend.times().preprocess.count(), 0.0);
    cv::Mat grey;
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    expect_photo_detections(backend.detect(grey), std::string(name) + " grey");
    EXPECT_TRUE(backend.detect(cv::Mat()).empty());
  }
}

TEST(OnnxBackend, ThresholdsAndMaxDetections) {
  const cv::Mat image = photo();
  OnnxParams p;
  p.conf_threshold = 0.5f;  // #5 (0.4) goes
  auto b = make(graph("v8.onnx"), p);
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(b.value()->detect(image).size(), 3u);
  p.conf_threshold = 0.3f;
  p.iou_threshold = 0.85f;  // #2 (IoU 17/21 with #1) stays
  b = make(graph("v8.onnx"), p);
  ASSERT_TRUE(b);
  const auto d = b.value()->detect(image);
  ASSERT_EQ(d.size(), 5u);
  expect_detection(d[2], {50.78125f, 0, 29.6875f, 39.0625f}, 0.56f, 2);  // #2: 32.5 / 0.64
  p.max_detections = 2;  // #7 and #4 survive NMS; #7 is dropped after clipping
  b = make(graph("v8.onnx"), p);
  ASSERT_TRUE(b);
  EXPECT_EQ(b.value()->detect(image).size(), 1u);
}

TEST(OnnxBackend, DynamicInputNeedsInputSize) {
  const fs::path model = graph("dynamic.onnx");
  EXPECT_EQ(error_of(make(model)), model.string() +
                                       ": the model's input images 1x3x?x? has a dynamic size: set "
                                       "input_size [w, h]");
  OnnxParams p;
  p.input_size = {96, 64};
  auto b = make(model, p);
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(b.value()->describe(), "onnx dynamic.onnx decoded 96x64 3 classes");
  // r = min(96 / 100, 64 / 60) = 0.96, 58 rows, top = round(2.9) = 3: #7 is now visible.
  const auto d = b.value()->detect(photo());
  ASSERT_EQ(d.size(), 5u);
  expect_detection(d[1], {35.5f / 0.96f, 11.625f / 0.96f, 9 / 0.96f, 18.75f / 0.96f}, 0.81f, 0);
}

TEST(OnnxBackend, LoadErrorsNameTheCauseAndTheFile) {
  testing::TempDir dir;
  const fs::path missing = dir.path() / "none.onnx";
  EXPECT_EQ(error_of(make(missing)), missing.string() + ": model file not found");
  const fs::path text = dir.write("notes.onnx", "this is a text file, not a model\n");
  EXPECT_EQ(error_of(make(text)).rfind(text.string() + ": not an ONNX model (", 0), 0u);
  const fs::path empty = dir.write("empty.onnx", "");
  EXPECT_EQ(error_of(make(empty)).rfind(empty.string() + ": not an ONNX model (", 0), 0u);
  OnnxParams p;
  p.input_size = {32, 32};
  const fs::path v8 = graph("v8.onnx");
  EXPECT_EQ(error_of(make(v8, p)),
            v8.string() +
                ": the model's input images 1x3x64x64 does not match input_size "
                "32x32 (0x0 = the model's size)");
  p = {};
  p.anchors = {{{10, 13}, {16, 30}, {33, 23}}, {{30, 61}, {62, 45}, {59, 119}}};
  const fs::path raw = graph("v7_raw.onnx");
  EXPECT_EQ(error_of(make(raw, p)),
            raw.string() +
                ": the model has 3 raw heads (p3 1x3x8x8x8, p4 1x3x4x4x8, p5 "
                "1x3x2x2x8) but 2 anchor sets are given");
}

TEST(OnnxBackend, End2EndNamesEveryOutputShape) {
  const fs::path model = graph("end2end.onnx");
  const std::string e = error_of(make(model));
  EXPECT_EQ(e.find('\n'), std::string::npos);
  EXPECT_EQ(e.rfind(model.string() + ": unsupported output layout (outputs: ", 0), 0u) << e;
  for (const char* s : {"num_dets 1x1", "det_boxes 1x100x4", "det_scores 1x100",
                        "det_classes 1x100", "expected three raw heads 1xAxHxWx(5+nc)"}) {
    EXPECT_NE(e.find(s), std::string::npos) << s << " not in: " << e;
  }
}

TEST(OnnxBackend, ClassMaps) {
  testing::TempDir dir;
  const fs::path v8 = graph("v8.onnx");
  OnnxParams p;
  p.class_map = dir.write("two.yaml", "classes: [CAR, BUS]\n");
  EXPECT_EQ(error_of(make(v8, p)), v8.string() + ": class map " + p.class_map.string() +
                                       " has 2 classes, the model outputs 3");
  p.class_map = dir.write("bad.yaml", "classes: [CAR, BUS]\nlabels: 3\n");
  EXPECT_EQ(error_of(make(v8, p)),
            p.class_map.string() + ":2: key 'labels': unknown key (not a setting here)");
  // `<model stem>.classes.yaml` beside the model is the default.
  const fs::path copy = dir.path() / "m.onnx";
  fs::copy_file(v8, copy);
  dir.write("m.classes.yaml", "classes: [VAN, CAR, BUS, TRAM]\n");
  auto b = make(copy);
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(b.value()->classes().names, (std::vector<std::string>{"VAN", "CAR", "BUS", "TRAM"}));
  dir.write("m.classes.yaml", "classes: [VAN, van]\n");
  EXPECT_NE(error_of(make(copy)).find("m.classes.yaml:1: key 'classes': class 1 'van'"),
            std::string::npos);
}

TEST(OnnxPrepared, GridExportLoadsOnlyAfterPrepareModel) {
  const fs::path grid = graph("grid.onnx");
  const std::string e = error_of(make(grid));
  EXPECT_EQ(e.rfind(grid.string() + ": OpenCV cannot load the model: ", 0), 0u) << e;
  EXPECT_NE(e.find("Identity"), std::string::npos) << e;
  EXPECT_NE(e.find("tools/prepare_model.py"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  // The prepared graph computes what numpy computes (make_graphs.py: grid_expected.bin).
  cv::dnn::Net net = cv::dnn::readNetFromONNX(graph("grid_prepared.onnx").string());
  cv::Mat blob(std::vector<int>{1, 3, 64, 64}, CV_32F, cv::Scalar(0.5));
  net.setInput(blob);
  const cv::Mat out = net.forward();
  ASSERT_EQ(out.dims, 3);
  ASSERT_EQ(out.size[1], 252);
  ASSERT_EQ(out.size[2], 8);
  std::ifstream in(graph("grid_expected.bin"), std::ios::binary);
  std::vector<float> expected(std::size_t{252} * 8);
  in.read(reinterpret_cast<char*>(expected.data()),
          static_cast<std::streamsize>(expected.size() * sizeof(float)));
  ASSERT_TRUE(in) << "grid_expected.bin is short";
  double worst = 0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    worst = std::max(worst, static_cast<double>(std::abs(out.ptr<float>()[i] - expected[i])));
  }
  EXPECT_LT(worst, 1e-4);
}

}  // namespace
}  // namespace evfuse::detect
