// `evfuse detect` and `evfuse bench detect` end to end, with ONNX graphs written at test time by
// tools/make_bench_graph.py.
//
// (a) A graph whose output is a constant table of boxes (network px) gives a known answer: the
//     OpenLABEL read back by io::read_openlabel holds, per image and in file-name order, exactly
//     the boxes YOLOv7's letterbox maps back into each image (three image sizes), after the score
//     threshold and class-aware NMS, with class names and scores; --draw writes one PNG per image.
// (b) Every bad input (model path, a non-ONNX file, an input size the model does not have, a class
//     map with fewer classes than the model, an --end2end graph (layout mismatch), an unknown
//     config key, an unreadable image after good ones...) is one line naming the cause, exit 2, and
//     nothing written: no --out file, no --draw folder, no staging folder.
#include <algorithm>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "detector_models.hpp"
#include "evfuse/io/openlabel.hpp"

namespace evfuse::it {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

constexpr int kNet = 416;
const std::vector<std::string> kTumtraf = {
    "PEDESTRIAN", "BICYCLE", "CAR", "MOTORCYCLE", "BUS", "TRUCK", "EMERGENCY_VEHICLE"};

// The fixed graph's candidates (network px). B is suppressed by A (same class, IoU ~0.85), C
// survives A (another class), D is under the 0.3 threshold, F reaches into the top padding of a
// 960x600 image and is clipped.
const NetBox kA{208, 208, 100, 50, 2, 0.9}, kB{212, 210, 100, 50, 2, 0.6},
    kC{208, 208, 100, 50, 5, 0.5}, kD{100, 300, 40, 40, 0, 0.2}, kE{60, 120, 40, 80, 0, 0.8},
    kF{300, 70, 60, 40, 1, 0.7};
const std::vector<NetBox> kTable = {kA, kB, kC, kD, kE, kF};
const std::vector<NetBox> kKept = {kA, kE, kF, kC};  // by descending score

struct Fixture {
  TempDir dir;
  fs::path model;
  Fixture() {
    model =
        make_graph(dir.path, "fixed", {"--layout", "fixed_boxes", "--boxes", boxes_arg(kTable)});
  }
  fs::path image(const std::string& name, cv::Size size, int seed) const {
    cv::Mat img(size, CV_8UC3);
    cv::randu(img, cv::Scalar::all(seed), cv::Scalar::all(seed + 60));
    cv::circle(img, {size.width / 2, size.height / 2}, size.height / 4, cv::Scalar(20, 200, 90),
               cv::FILLED);
    const fs::path p = dir.path / "images" / name;
    fs::create_directories(p.parent_path());
    EXPECT_TRUE(cv::imwrite(p.string(), img));
    return p;
  }
};

void expect_frame(const io::LabelFrame& f, cv::Size size, const std::vector<NetBox>& kept) {
  ASSERT_EQ(f.objects.size(), kept.size()) << "frame " << f.index;
  std::vector<io::LabelObject> objects = f.objects;
  std::sort(objects.begin(), objects.end(),
            [](const auto& a, const auto& b) { return *a.score > *b.score; });
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const io::LabelObject& o = objects[i];
    const std::vector<double> want = to_source(kept[i], size.width, size.height, kNet);
    EXPECT_EQ(o.type, kTumtraf[static_cast<std::size_t>(kept[i].class_id)]);
    ASSERT_TRUE(o.score.has_value());
    EXPECT_NEAR(*o.score, kept[i].score, 1e-6);
    EXPECT_NEAR(o.box.x_center, want[0], 1e-3) << "frame " << f.index << " box " << i;
    EXPECT_NEAR(o.box.y_center, want[1], 1e-3) << "frame " << f.index << " box " << i;
    EXPECT_NEAR(o.box.width, want[2], 1e-3) << "frame " << f.index << " box " << i;
    EXPECT_NEAR(o.box.height, want[3], 1e-3) << "frame " << f.index << " box " << i;
  }
}

TEST(DetectCli, ImagesGiveTheKnownBoxesInFileNameOrder) {
  if (!python_has_onnx()) FAIL() << kNeedOnnx << " (deploy/install-deps.sh installs it)";
  Fixture fx;
  // Written out of order; frames follow the sorted file names.
  fx.image("b_second.png", {640, 480}, 10);
  fx.image("c_third.jpg", {800, 800}, 50);
  fx.image("a_first.png", {960, 600}, 90);
  const fs::path out = fx.dir.path / "det.json";
  const fs::path draw = fx.dir.path / "draw";
  const Outcome r = run_evfuse({"detect", "--model", fx.model.string(), "--images",
                                (fx.dir.path / "images").string(), "--out", out.string(), "--draw",
                                draw.string(), "--json", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // --quiet
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["frames"], 3);
  EXPECT_EQ(summary["detections"], 12);
  EXPECT_EQ(summary["classes"],
            nlohmann::json({{"BICYCLE", 3}, {"CAR", 3}, {"PEDESTRIAN", 3}, {"TRUCK", 3}}));
  EXPECT_GT(summary["inference"]["mean_ms"].get<double>(), 0);
  EXPECT_EQ(summary["model"], "onnx fixed.onnx yolov8 416x416 7 classes");

  auto labels = io::read_openlabel(out);
  ASSERT_TRUE(labels.ok()) << labels.error().message;
  EXPECT_EQ(labels->annotator, "evfuse detect");
  EXPECT_EQ(labels->coordinate_frame, "rgb_pixels");
  EXPECT_EQ(labels->image_width, 960);
  EXPECT_EQ(labels->image_height, 600);
  ASSERT_EQ(labels->frames.size(), 3U);
  const std::vector<std::pair<std::string, cv::Size>> files = {
      {"a_first.png", {960, 600}}, {"b_second.png", {640, 480}}, {"c_third.jpg", {800, 800}}};
  for (std::size_t i = 0; i < files.size(); ++i) {
    const io::LabelFrame& f = labels->frames[i];
    EXPECT_EQ(f.index, static_cast<std::int64_t>(i));
    EXPECT_EQ(f.image_file_name, files[i].first);
    expect_frame(f, files[i].second, kKept);
    // --draw: one PNG per image, of the image's size, named after it.
    const cv::Mat png =
        cv::imread((draw / (fs::path(files[i].first).stem().string() + ".png")).string());
    ASSERT_FALSE(png.empty()) << files[i].first;
    EXPECT_EQ(png.size(), files[i].second);
  }
  // The clipped box: F's top edge lies in the padding of the 960x600 letterbox (top = 78 px).
  EXPECT_NEAR(to_source(kF, 960, 600, kNet)[3], 12.0 / (416.0 / 960.0), 1e-9);
}

TEST(DetectCli, OptionsOverrideTheConfigAndOneImageOrAVideoWork) {
  if (!python_has_onnx()) FAIL() << kNeedOnnx << " (deploy/install-deps.sh installs it)";
  Fixture fx;
  const fs::path img = fx.image("one.png", {960, 600}, 30);
  const fs::path out = fx.dir.path / "one.json";
  // --conf 0.1 lets D through; the frame of --image is 0.
  Outcome r = run_evfuse({"detect", "--model", fx.model.string(), "--image", img.string(), "--conf",
                          "0.1", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  auto labels = io::read_openlabel(out);
  ASSERT_TRUE(labels.ok()) << labels.error().message;
  ASSERT_EQ(labels->frames.size(), 1U);
  expect_frame(labels->frames[0], {960, 600}, {kA, kE, kF, kC, kD});
  // --iou 0.95: B is no longer suppressed by A.
  r = run_evfuse({"detect", "--model", fx.model.string(), "--image", img.string(), "--iou", "0.95",
                  "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  labels = io::read_openlabel(out);
  ASSERT_TRUE(labels.ok());
  expect_frame(labels->frames[0], {960, 600}, {kA, kE, kF, kB, kC});

  // --model over a config whose backend is the cluster detector runs the model.
  std::string eb = read_text(kConfigDir + "/detector_eb.yaml");
  eb = replace_once(eb, "../dds/evfuse_profiles.xml", kProfiles);
  const fs::path eb_config = fx.dir.write("detector_eb.yaml", eb);
  r = run_evfuse({"detect", "--model", fx.model.string(), "--config", eb_config.string(), "--image",
                  img.string(), "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  labels = io::read_openlabel(out);
  ASSERT_TRUE(labels.ok());
  expect_frame(labels->frames[0], {960, 600}, kKept);

  const fs::path video = fx.dir.path / "clip.avi";
  {
    cv::VideoWriter w(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, {960, 600});
    ASSERT_TRUE(w.isOpened());
    const cv::Mat frame = cv::imread(img.string());
    for (int i = 0; i < 4; ++i) w.write(frame);
  }
  r = run_evfuse({"detect", "--model", fx.model.string(), "--video", video.string(), "--out",
                  out.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  labels = io::read_openlabel(out);
  ASSERT_TRUE(labels.ok());
  ASSERT_EQ(labels->frames.size(), 4U);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(labels->frames[i].index, static_cast<std::int64_t>(i));
    expect_frame(labels->frames[i], {960, 600}, kKept);
  }
  EXPECT_EQ(labels->frames[2].t, Microseconds(200000));  // 10 fps
}

/// @brief Runs `evfuse detect ARGS --out OUT --draw DRAW` and checks the failure contract.
void expect_fails_writing_nothing(const Fixture& fx, std::vector<std::string> args,
                                  const std::string& cause) {
  const fs::path out = fx.dir.path / "never.json";
  const fs::path draw = fx.dir.path / "never_draw";
  args.insert(args.begin(), "detect");
  for (const std::string& a :
       {std::string("--out"), out.string(), std::string("--draw"), draw.string()}) {
    args.push_back(a);
  }
  const Outcome r = run_evfuse(args);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("evfuse detect: ", 0), 0U) << r.err;
  EXPECT_NE(r.err.find(cause), std::string::npos) << "expected '" << cause << "' in: " << r.err;
  EXPECT_FALSE(fs::exists(out)) << r.err;
  EXPECT_FALSE(fs::exists(draw)) << r.err;
  for (const auto& e : fs::directory_iterator(fx.dir.path)) {
    EXPECT_EQ(e.path().filename().string().find(".never_draw"), std::string::npos)
        << "staging folder left: " << e.path();
  }
}

TEST(DetectCli, BadInputIsOneLineExit2AndNothingWritten) {
  if (!python_has_onnx()) FAIL() << kNeedOnnx << " (deploy/install-deps.sh installs it)";
  Fixture fx;
  fx.image("a.png", {960, 600}, 10);
  fx.image("b.png", {960, 600}, 20);
  const std::string images = (fx.dir.path / "images").string();
  const std::string model = fx.model.string();

  expect_fails_writing_nothing(
      fx, {"--model", (fx.dir.path / "none.onnx").string(), "--images", images},
      "--model: model file not found: '" + (fx.dir.path / "none.onnx").string() + "'");
  const fs::path text = fx.dir.path / "text.onnx";
  std::ofstream(text) << "this is not a model\n";
  expect_fails_writing_nothing(fx, {"--model", text.string(), "--images", images},
                               text.string() + ": not an ONNX model");
  // The model's input is 416x416; a config asking for 320x320 is refused.
  std::string yaml = read_text(kConfigDir + "/detector_rgb.yaml");
  yaml = replace_once(yaml, "input_size: [0, 0]", "input_size: [320, 320]");
  yaml = replace_once(yaml, "../dds/evfuse_profiles.xml", kProfiles);
  const fs::path config = fx.dir.write("detector.yaml", yaml);
  expect_fails_writing_nothing(fx,
                               {"--model", model, "--config", config.string(), "--images", images},
                               "does not match input_size 320x320");
  // A layout mismatch (YOLOv7 --end2end: NMS inside the graph) names every output shape.
  auto graphs = start({kPython, EVFUSE_SOURCE_DIR "/tests/unit/detect/make_graphs.py",
                       (fx.dir.path / "graphs").string()});
  ASSERT_EQ(graphs.wait(std::chrono::milliseconds(120000)), 0) << graphs.err();
  expect_fails_writing_nothing(
      fx, {"--model", (fx.dir.path / "graphs" / "end2end.onnx").string(), "--images", images},
      "unsupported output layout (outputs: ");
  const fs::path three = fx.dir.write("three.yaml", "classes: [CAR, TRUCK, BUS]\n");
  expect_fails_writing_nothing(
      fx, {"--model", model, "--class-map", three.string(), "--images", images},
      "has 3 classes, the model outputs 7");
  // An unknown key of the config names its file and line.
  const fs::path typo = fx.dir.write(
      "typo.yaml", replace_once(yaml, "    threads: 1", "    threads: 1\n    thread: 2"));
  const auto line_after_threads =
      std::count(yaml.begin(), yaml.begin() + static_cast<long>(yaml.find("    threads: 1")),
                 '\n') +
      2;
  expect_fails_writing_nothing(fx,
                               {"--model", model, "--config", typo.string(), "--images", images},
                               typo.string() + ":" + std::to_string(line_after_threads) +
                                   ": key 'detector.onnx.thread': unknown key");
  expect_fails_writing_nothing(fx, {"--model", model}, "give exactly one of");
  expect_fails_writing_nothing(fx, {"--model", model, "--images", images, "--image", "x.png"},
                               "give exactly one of");
  expect_fails_writing_nothing(
      fx, {"--model", model, "--images", (fx.dir.path / "missing").string()}, "no such folder");
  expect_fails_writing_nothing(fx, {"--model", model, "--video", (fx.dir.path / "v.avi").string()},
                               "no such file");
  // Two good images, then one that cannot be decoded: the PNGs already drawn are removed too.
  std::ofstream(fx.dir.path / "images" / "c.png") << "not a png";
  expect_fails_writing_nothing(fx, {"--model", model, "--images", images},
                               "c.png: cannot read the image");
}

// --timestamps gives each image its capture time (t_us) from a frame,t_us CSV; a CSV without a
// row for an image is one line, exit 2, nothing written.
TEST(DetectCli, TimestampsCsvStampsTheFrames) {
  if (!python_has_onnx()) FAIL() << kNeedOnnx << " (deploy/install-deps.sh installs it)";
  Fixture fx;
  fx.image("000001.png", {960, 600}, 10);
  fx.image("000000.png", {960, 600}, 20);
  const fs::path csv = fx.dir.write("t.csv", "frame,t_us\n000000.png,20000\n000001.png,60000\n");
  const fs::path out = fx.dir.path / "det.json";
  const std::string images = (fx.dir.path / "images").string();
  const Outcome r = run_evfuse({"detect", "--model", fx.model.string(), "--images", images,
                                "--timestamps", csv.string(), "--out", out.string(), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto labels = io::read_openlabel(out);
  ASSERT_TRUE(labels.ok()) << labels.error().message;
  ASSERT_EQ(labels->frames.size(), 2U);
  EXPECT_EQ(labels->frames[0].t, Microseconds(20'000));
  EXPECT_EQ(labels->frames[1].t, Microseconds(60'000));
  const fs::path short_csv = fx.dir.write("short.csv", "frame,t_us\n000000.png,20000\n");
  expect_fails_writing_nothing(
      fx, {"--model", fx.model.string(), "--images", images, "--timestamps", short_csv.string()},
      "--timestamps " + short_csv.string() + ": no row for 000001.png");
  const fs::path bad_csv = fx.dir.write("bad.csv", "name,t\n");
  expect_fails_writing_nothing(
      fx, {"--model", fx.model.string(), "--images", images, "--timestamps", bad_csv.string()},
      "--timestamps: ");
}

TEST(DetectCli, ExistingOutputsAreLeftAloneOnFailure) {
  if (!python_has_onnx()) FAIL() << kNeedOnnx << " (deploy/install-deps.sh installs it)";
  Fixture fx;
  const fs::path img = fx.image("a.png", {960, 600}, 10);
  const fs::path out = fx.dir.write("old.json", "old content\n");
  const Outcome r = run_evfuse({"detect", "--model", (fx.dir.path / "none.onnx").string(),
                                "--image", img.string(), "--out", out.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(read_text(out), "old content\n");
}

// `evfuse bench detect --json`: structure only (speed is not asserted in tests).
TEST(DetectBench, JsonReportsEveryStagePerModelAndThreadCount) {
  if (!python_has_onnx()) FAIL() << kNeedOnnx << " (deploy/install-deps.sh installs it)";
  Fixture fx;
  const fs::path small = make_graph(fx.dir.path, "small", {"--layout", "yolov8_small"});
  const Outcome r =
      run_evfuse({"bench", "detect", "--json", "--repeat", "2", "--warmup", "1", "--model",
                  "fixed=" + fx.model.string(), "--model", "small=" + small.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frame"], "960x600");
  EXPECT_EQ(j["repeat"], 2);
  for (const char* m : {"fixed", "small"}) {
    ASSERT_TRUE(j["models"].contains(m)) << m;
    for (const char* t : {"1", "2"}) {
      const auto& s = j["models"][m]["threads"][t];
      for (const char* stage : {"letterbox", "inference", "decode_nms", "total"}) {
        EXPECT_GT(s[stage]["median_ms"].get<double>(), 0) << m << " " << t << " " << stage;
        EXPECT_GE(s[stage]["p90_ms"].get<double>(), s[stage]["median_ms"].get<double>());
      }
    }
  }
  EXPECT_EQ(j["models"]["fixed"]["threads"]["1"]["detections"], 4);
  EXPECT_EQ(j["models"]["small"]["describe"], "onnx small.onnx yolov8 416x416 7 classes");
  // A model that cannot be loaded is named, exit 2.
  const Outcome bad = run_evfuse({"bench", "detect", "--json", "--repeat", "1", "--model",
                                  "none=" + (fx.dir.path / "none.onnx").string()});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("none: "), std::string::npos) << bad.err;
}

// The default models: the trained ones when they exist, the generated YOLOv7-tiny-shaped graph
// (or the reason it is missing).
TEST(DetectBench, DefaultModelsAreMeasuredOrSkippedWithAReason) {
  const Outcome r =
      run_evfuse({"bench", "detect", "--json", "--repeat", "1", "--warmup", "0", "--threads", "2"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* m : {"rgb", "eb", "yolov7_tiny_shaped"}) {
    EXPECT_TRUE(j["models"].contains(m) != j["skipped"].contains(m)) << m << ": " << j.dump();
  }
  if (j["models"].contains("yolov7_tiny_shaped")) {
    EXPECT_EQ(j["models"]["yolov7_tiny_shaped"]["describe"],
              "onnx yolov7_tiny_shaped.onnx yolov7_raw 640x640 80 classes");
  }
}

}  // namespace
}  // namespace evfuse::it
