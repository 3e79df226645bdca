// `evfuse simulate` as users run it: the real binary writes a recording that `evfuse inspect`
// decodes without errors and whose figures match the summary; --help documents every option;
// bad options give one clear message and a non-zero exit code; --from-video on a real video.

#include <algorithm>

#include "helpers.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;

Outcome run(const std::vector<std::string>& args) { return run_evfuse(args); }

TEST(Simulate, RecordingDecodesWithInspect) {
  TempDir dir;
  const auto out = (dir.path / "rec").string();
  const Outcome sim = run({"simulate", "--out", out, "--seconds", "1", "--seed", "1", "--scene",
                           "night-lit", "--rgb-size", "480x300", "--rgb-fps", "25", "--json"});
  ASSERT_EQ(sim.code, 0) << sim.err;
  EXPECT_NE(sim.err.find("simulate: 100%"), std::string::npos) << "progress on stderr";
  const auto s = nlohmann::json::parse(sim.out);
  EXPECT_EQ(s["frames"], 25);
  EXPECT_GT(s["flicker_fraction_100hz"].get<double>(), 0.3);
  EXPECT_EQ(s["transform"].size(), 9u);
  for (const char* f : {"rgb/000000.png", "rgb/000024.png", "rgb_timestamps.csv", "events.raw",
                        "calibration_gt.yaml", "labels_rgb.json", "labels_eb.json"})
    EXPECT_TRUE(std::filesystem::exists(dir.path / "rec" / f)) << f;
  const Outcome ins = run({"inspect", out + "/events.raw", "--json"});
  ASSERT_EQ(ins.code, 0) << ins.err;
  const auto j = nlohmann::json::parse(ins.out);
  EXPECT_EQ(j["format"], "evt3");
  EXPECT_EQ(j["width"], 640);
  EXPECT_EQ(j["height"], 480);
  EXPECT_EQ(j["errors"], 0);
  EXPECT_EQ(j["events"], s["events"]);
  EXPECT_EQ(j["on"], s["on"]);
  EXPECT_EQ(j["off"], s["off"]);
  EXPECT_LT(j["t_max_us"].get<std::int64_t>(), 1'020'000);
  EXPECT_EQ(read_text(dir.path / "rec" / "rgb_timestamps.csv").substr(0, 28),
            "frame,t_us\n000000.png,20000\n");
}

TEST(Simulate, HelpDocumentsEveryOption) {
  const Outcome h = run({"simulate", "--help"});
  ASSERT_EQ(h.code, 0);
  for (const char* o : {"--out",
                        "--seconds",
                        "--seed",
                        "--scene",
                        "--rgb-size",
                        "--rgb-fps",
                        "--exposure-ms",
                        "--event-size",
                        "--event-step-us",
                        "--transform",
                        "--transform-model",
                        "--objects",
                        "--standing",
                        "--parked",
                        "--shake",
                        "--shadows",
                        "--wiggle",
                        "--noise",
                        "--noise-rate",
                        "--contrast",
                        "--contrast-sigma",
                        "--refractory-us",
                        "--hot-pixels",
                        "--gallery",
                        "--from-video",
                        "--json",
                        "--quiet",
                        "night-lit",
                        "rgb_timestamps.csv"})
    EXPECT_NE(h.out.find(o), std::string::npos) << o;
}

TEST(Simulate, BadOptionsFailWithOneClearMessage) {
  TempDir dir;
  const auto out = (dir.path / "bad").string();
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const Case cases[] = {
      {{"--scene", "dusk"}, "--scene 'dusk': expected day, night-lit or night-dark"},
      {{"--rgb-size", "1920"}, "--rgb-size '1920': expected WxH"},
      {{"--transform", "1 0 0 0 1"}, "--transform: expected 9 numbers"},
      {{"--transform", "1 0 0 0 1 0 0.001 0 1", "--transform-model", "affine"},
       "--transform: an affine transform needs the last row 0 0 1"},
      {{"--rgb-fps", "0"}, "--rgb-fps: expected 1..240 Hz"},
      {{"--from-video", "/nonexistent.avi"}, "/nonexistent.avi: cannot open the video"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args{"simulate", "--out", out, "--quiet"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const Outcome o = run(args);
    EXPECT_EQ(o.code, 2) << c.message;
    EXPECT_NE(o.err.find(c.message), std::string::npos) << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  }
  EXPECT_NE(run({"simulate", "--out", out, "--shadows", "maybe"}).code, 0);
  EXPECT_NE(run({"simulate", "--seconds", "1"}).code, 0);  // --out is required
}

TEST(Simulate, FromVideoGivesDecodableEvents) {
  const std::string video = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
  if (!std::filesystem::exists(video)) GTEST_SKIP() << "missing test data: " << video;
  TempDir dir;
  const auto out = (dir.path / "video").string();
  const Outcome sim =
      run({"simulate", "--out", out, "--from-video", video, "--seconds", "1", "--json", "--quiet"});
  ASSERT_EQ(sim.code, 0) << sim.err;
  const auto s = nlohmann::json::parse(sim.out);
  EXPECT_EQ(s["scene"], "video");
  EXPECT_GT(s["events"].get<std::uint64_t>(), 1000u);
  const Outcome ins = run({"inspect", out + "/events.raw", "--json"});
  ASSERT_EQ(ins.code, 0) << ins.err;
  const auto j = nlohmann::json::parse(ins.out);
  EXPECT_EQ(j["errors"], 0);
  EXPECT_EQ(j["events"], s["events"]);
  EXPECT_NE(read_text(dir.path / "video" / "labels_rgb.json").find("no ground-truth objects"),
            std::string::npos);
}

}  // namespace
}  // namespace evfuse::it
