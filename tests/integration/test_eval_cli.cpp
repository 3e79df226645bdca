// `evfuse eval` and `evfuse perturb-labels` as users run them, on a simulator recording (1 s,
// night-lit, 960x600 at 25 fps): ground
// truth against itself gives AP 1 everywhere; simulated detections give a table, a JSON report
// with the scenario group and readable PNG plots; bad files and options give one clear line and
// exit code 2; empty files, NaN scores and frames only in one file are handled.

#include <optional>

#include <opencv2/imgcodecs.hpp>

#include "helpers.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;

Outcome run(const std::vector<std::string>& args) { return run_evfuse(args); }

std::optional<std::filesystem::path> g_recording;

/// A 1 s night-lit recording with labels, made once per test process.
const std::filesystem::path& recording() {
  if (!g_recording) {
    const auto d =
        std::filesystem::temp_directory_path() / ("evfuse-it-eval-" + std::to_string(getpid()));
    const Outcome sim =
        run({"simulate", "--out", d.string(), "--seconds", "1", "--seed", "3", "--scene",
             "night-lit", "--rgb-size", "960x600", "--rgb-fps", "25", "--quiet"});
    EXPECT_EQ(sim.code, 0) << sim.err;
    g_recording = d;
  }
  return *g_recording;
}

struct Cleanup {
  ~Cleanup() {
    if (g_recording) std::filesystem::remove_all(*g_recording);
  }
};

TEST(Eval, GroundTruthAgainstItselfIsPerfect) {
  const std::string gt = (recording() / "labels_rgb.json").string();
  const Outcome r = run({"eval", "--gt", gt, "--pred", gt, "--metric", "coco", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_FALSE(j["classes"].empty());
  for (const auto& [name, c] : j["classes"].items()) {
    EXPECT_DOUBLE_EQ(c["ap"].get<double>(), 1.0) << name;
    EXPECT_EQ(c["fp"], 0) << name;
    EXPECT_EQ(c["fn"], 0) << name;
  }
  EXPECT_DOUBLE_EQ(j["map"].get<double>(), 1.0);
}

TEST(Eval, SimulatedDetectionsGiveTablesJsonAndPlots) {
  TempDir dir;
  const std::string gt = (recording() / "labels_rgb.json").string();
  const std::string pred = (dir.path / "pred.json").string();
  const Outcome p = run({"perturb-labels", "--in", gt, "--out", pred, "--miss-rate", "0.2",
                         "--false-positives", "1", "--seed", "5"});
  ASSERT_EQ(p.code, 0) << p.err;
  const Outcome again = run({"perturb-labels", "--in", gt, "--out", pred + ".2", "--miss-rate",
                             "0.2", "--false-positives", "1", "--seed", "5"});
  ASSERT_EQ(again.code, 0);
  EXPECT_EQ(read_text(pred), read_text(pred + ".2")) << "same seed, same file";
  const auto plots = dir.path / "plots";
  const Outcome r = run({"eval", "--gt", gt, "--pred", "SIM=" + pred, "--by", "scenario", "--json",
                         "--plots", plots.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["metric"], "voc");
  const double map = j["map"].get<double>();
  EXPECT_GT(map, 0.3);
  EXPECT_LT(map, 0.95);  // misses and false positives cost AP
  ASSERT_TRUE(j["groups"]["scenario"].contains("night-lit")) << j["groups"].dump();
  EXPECT_DOUBLE_EQ(j["groups"]["scenario"]["night-lit"]["map"].get<double>(), map);
  for (const auto& [name, c] : j["classes"].items()) {
    EXPECT_EQ(c["tp"].get<int>() + c["fn"].get<int>(), c["gt"].get<int>()) << name;
    EXPECT_EQ(c["tp"].get<int>() + c["fp"].get<int>(), c["det"].get<int>()) << name;
    const cv::Mat png = cv::imread((plots / ("pr_" + name + ".png")).string());
    ASSERT_FALSE(png.empty()) << "no PR plot for " << name;
    EXPECT_EQ(png.cols, 800);
    EXPECT_EQ(png.rows, 600);
  }
  EXPECT_FALSE(cv::imread((plots / "ablation_SIM.png").string()).empty());
  const Outcome md = run({"eval", "--gt", gt, "--pred", "SIM=" + pred, "--pred", "GT=" + gt, "--by",
                          "scenario", "--markdown"});
  ASSERT_EQ(md.code, 0) << md.err;
  EXPECT_NE(md.out.find("| Class | SIM AP | SIM P | SIM R | GT AP | GT P | GT R |"),
            std::string::npos)
      << md.out;
  EXPECT_NE(md.out.find("**scenario = night-lit**"), std::string::npos) << md.out;
  EXPECT_NE(md.out.find("| **mAP** |"), std::string::npos);
}

TEST(Eval, MalformedFileNamesTheJsonPath) {
  TempDir dir;
  const auto bad = dir.write("bad.json", R"({"openlabel": {"metadata": {"schema_version": "1.0.0"},
    "objects": {"1": {"type": "CAR"}},
    "frames": {"0": {"frame_properties": {"timestamp": 0},
      "objects": {"1": {"object_data": {"type": "CAR",
        "bbox": [{"name": "full_bbox", "val": [1, 2, 3]}]}}}}}}})");
  const Outcome r = run({"eval", "--gt", bad.string(), "--pred", bad.string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad.json: openlabel.frames.0.objects.1.object_data.bbox[0].val: "
                       "expected 4 numbers"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  const auto truncated = dir.write("cut.json", R"({"openlabel": {"metadata": )");
  const Outcome c = run({"eval", "--gt", truncated.string(), "--pred", bad.string()});
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.err.find("cut.json: not valid JSON"), std::string::npos) << c.err;
  const Outcome missing = run({"eval", "--gt", (dir.path / "nope.json").string(), "--pred", "x"});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("nope.json"), std::string::npos);
}

TEST(Eval, EmptyFilesNanScoresAndFramesInOneFile) {
  TempDir dir;
  const auto empty =
      dir.write("empty.json", R"({"openlabel": {"metadata": {"schema_version": "1.0.0"}}})");
  const Outcome e = run({"eval", "--gt", empty.string(), "--pred", empty.string(), "--json"});
  ASSERT_EQ(e.code, 0) << e.err;
  const auto je = nlohmann::json::parse(e.out);
  EXPECT_TRUE(je["classes"].empty());
  EXPECT_TRUE(je["map"].is_null());
  const auto gt = dir.write("gt.json", R"({"openlabel": {"metadata": {"schema_version": "1.0.0"},
    "objects": {"1": {"type": "CAR"}},
    "frames": {"0": {"frame_properties": {"timestamp": 0}, "objects": {"1": {"object_data": {
        "type": "CAR", "bbox": [{"name": "full_bbox", "val": [10, 10, 4, 4]}]}}}},
               "1": {"frame_properties": {"timestamp": 0.04}}}}})");
  const auto pred =
      dir.write("pred.json", R"({"openlabel": {"metadata": {"schema_version": "1.0.0"},
    "frames": {
      "0": {"objects": {
        "a": {"object_data": {"type": "CAR", "bbox": [{"name": "full_bbox", "val": [10, 10, 4, 4],
              "attributes": {"num": [{"name": "score", "val": "NaN"}]}}]}},
        "b": {"object_data": {"type": "CAR", "bbox": [{"name": "full_bbox", "val": [10, 10, 4, 4],
              "attributes": {"num": [{"name": "score", "val": 0.9}]}}]}},
        "c": {"object_data": {"type": "UFO", "bbox": [{"name": "full_bbox", "val": [50, 50, 4, 4],
              "attributes": {"num": [{"name": "score", "val": 0.8}]}}]}}}},
      "9": {"objects": {}}}}})");
  const Outcome r = run({"eval", "--gt", gt.string(), "--pred", pred.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("skipped 1 object(s), first: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("frames.0.objects.a.object_data.bbox.attributes.num.score"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("1 frame(s) without ground truth skipped"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["classes"]["CAR"]["ap"].get<double>(), 1.0);
  EXPECT_TRUE(j["classes"]["UFO"]["ap"].is_null());
  EXPECT_EQ(j["classes_without_gt"], nlohmann::json::array({"UFO"}));
  EXPECT_EQ(j["pred_frames_without_gt"], 1);
  EXPECT_EQ(j["gt_frames_without_pred"], 1);
  // Frames without timestamps cannot be paired by time.
  const Outcome t =
      run({"eval", "--gt", gt.string(), "--pred", pred.string(), "--match-time-us", "1000"});
  EXPECT_EQ(t.code, 2);
  EXPECT_NE(t.err.find("predictions frame 0 has no timestamp"), std::string::npos) << t.err;
}

TEST(Eval, BadOptionsAreOneLineAndExit2) {
  const std::string gt = (recording() / "labels_rgb.json").string();
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"eval", "--gt", gt, "--pred", gt, "--iou", "1.5"},
           {"eval", "--gt", gt, "--pred", gt, "--metric", "map"},
           {"eval", "--gt", gt, "--pred", gt, "--ignore", "1,2,3"},
           {"eval", "--gt", gt},
           {"perturb-labels", "--in", gt, "--out", "/tmp/x.json", "--miss-rate", "2"}}) {
    const Outcome r = run(args);
    EXPECT_EQ(r.code, 2) << args.back() << ": " << r.err;
    EXPECT_FALSE(r.err.empty());
  }
  const Outcome h = run({"eval", "--help"});
  EXPECT_EQ(h.code, 0);
  for (const char* opt : {"--gt", "--pred", "--metric", "--iou", "--conf", "--by", "--min-height",
                          "--ignore", "--match-time-us", "--json", "--markdown", "--plots"}) {
    EXPECT_NE(h.out.find(opt), std::string::npos) << opt;
  }
}

Cleanup cleanup;

}  // namespace
}  // namespace evfuse::it
