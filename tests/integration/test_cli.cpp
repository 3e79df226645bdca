// The `evfuse` command line: `inspect --json` reproduces the golden figures of the real
// recordings (../shared/data/events/README.md); bad input gives a clear error and exit code.
#include <iostream>

#include "helpers.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;
const std::string kData = EVFUSE_SHARED_DATA_DIR "/events";

Outcome run(const std::vector<std::string>& args) { return run_evfuse(args, milliseconds(30000)); }

struct Golden {
  std::string file, format;
  int width, height;
  std::uint64_t events, off, on;
  std::int64_t t_min, t_max, sum_t;
  std::uint64_t sum_x, sum_y, triggers;
};

const Golden kGolden[] = {
    {"gen41_evk3_1280x720.evt3.raw", "evt3", 1280, 720, 219596, 104064, 115532, 11718656, 11727457,
     2574324900467, 159113225, 85638051, 0},
    {"evt3_with_triggers_1280x720.raw", "evt3", 1280, 720, 82469, 41030, 41439, 14224870, 15476187,
     1222326831810, 42078718, 31656267, 2},
    {"gen3_640x480.evt2.raw", "evt2", 640, 480, 539481, 171626, 367855, 1317888, 1367888,
     724340275912, 171811022, 110162026, 0},
    {"ncars_car_sample.dat", "dat", 0, 0, 2009, 659, 1350, 0, 99952, 98196680, 93457, 40463, 0},
};

TEST(Cli, InspectReproducesEveryGoldenFigure) {
  for (const Golden& g : kGolden) {
    const auto path = kData + "/" + g.file;
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing test data: " << path;
    const Outcome o = run({"inspect", path, "--json"});
    ASSERT_EQ(o.code, 0) << o.err;
    const auto j = nlohmann::json::parse(o.out);
    EXPECT_EQ(j.size(), 13u) << o.out;
    EXPECT_EQ(j["format"], g.format) << g.file;
    EXPECT_EQ(j["width"], g.width) << g.file;
    EXPECT_EQ(j["height"], g.height) << g.file;
    EXPECT_EQ(j["events"], g.events) << g.file;
    EXPECT_EQ(j["off"], g.off) << g.file;
    EXPECT_EQ(j["on"], g.on) << g.file;
    EXPECT_EQ(j["t_min_us"], g.t_min) << g.file;
    EXPECT_EQ(j["t_max_us"], g.t_max) << g.file;
    EXPECT_EQ(j["sum_t_us"], g.sum_t) << g.file;
    EXPECT_EQ(j["sum_x"], g.sum_x) << g.file;
    EXPECT_EQ(j["sum_y"], g.sum_y) << g.file;
    EXPECT_EQ(j["triggers"], g.triggers) << g.file;
    EXPECT_EQ(j["errors"], 0) << g.file;
  }
}

TEST(Cli, InspectTextWithFormatOverride) {
  TempDir dir;
  const auto f = dir.write("events.log", "# t x y p\n10 1 2 1\n20,3,4,0\n30 5 6 1\n");
  const Outcome o = run({"inspect", f.string(), "--format", "csv", "--json"});
  ASSERT_EQ(o.code, 0) << o.err;
  const auto j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["events"], 3);
  EXPECT_EQ(j["on"], 2);
  EXPECT_EQ(j["sum_t_us"], 60);
  EXPECT_EQ(j["sum_x"], 9);
}

TEST(Cli, InspectErrorsAreClear) {
  const Outcome missing = run({"inspect", "/nonexistent/rec.raw", "--json"});
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("/nonexistent/rec.raw"), std::string::npos) << missing.err;
  EXPECT_TRUE(missing.out.empty());
  const Outcome bad = run({"inspect", "x.raw", "--format", "evt9"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--format 'evt9'"), std::string::npos) << bad.err;
}

// A report that never reached its reader is a failed run: a full stdout exited 0 before.
TEST(Cli, AFullStandardOutputFailsTheRun) {
  const std::string rec = kData + "/gen3_640x480.evt2.raw";
  if (!std::filesystem::exists(rec)) GTEST_SKIP() << "missing test data: " << rec;
  auto p = start({"/bin/sh", "-c", kEvfuse + " inspect " + rec + " --json > /dev/full"});
  EXPECT_EQ(p.wait(milliseconds(30000)), 1);
  EXPECT_NE(p.err().find("evfuse: cannot write standard output"), std::string::npos) << p.err();
}

TEST(Cli, InspectCountsCorruptionWithoutFailing) {
  const auto path = kData + "/gen3_640x480.evt2.raw";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing test data: " << path;
  TempDir dir;
  std::string bytes = read_text(path);
  const std::size_t body = bytes.size() / 2;
  for (std::size_t i = 0; i < 64; ++i) bytes[body + 4 * i + 3] = static_cast<char>(0xF0);
  bytes.resize(bytes.size() - 3);  // truncated mid-word
  const auto f = dir.write("damaged.evt2.raw", bytes);
  const Outcome o = run({"inspect", f.string(), "--json"});
  ASSERT_EQ(o.code, 0) << o.err;
  const auto j = nlohmann::json::parse(o.out);
  EXPECT_GT(j["errors"].get<int>(), 0);
  EXPECT_GT(j["events"].get<int>(), 539481 - 200);
  EXPECT_LT(j["events"].get<int>(), 539481);
}

TEST(Cli, IntrinsicsOnOpencvDocChessboards) {
  const std::string data = "/usr/share/doc/opencv-doc/examples/data";
  if (!std::filesystem::exists(data + "/left01.jpg")) {
    GTEST_SKIP() << "missing " << data << "/left01.jpg (package opencv-doc)";
  }
  TempDir dir;
  const auto out = (dir.path / "rgb.yaml").string();
  const Outcome o = run({"intrinsics", "--images", data + "/left*.jpg", "--board", "9x6",
                         "--square", "25", "--out", out, "--json"});
  ASSERT_EQ(o.code, 0) << o.err;
  const auto j = nlohmann::json::parse(o.out);
  EXPECT_LT(j["rms_px"].get<double>(), 0.5);
  EXPECT_EQ(j["used"], 13);  // left01..left14 without left10
  EXPECT_EQ(j["image_width"], 640);
  EXPECT_EQ(j["image_height"], 480);
  const std::string yaml = read_text(out);
  EXPECT_NE(yaml.find("format: evfuse.intrinsics.v1"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("rms_px"), std::string::npos);
  std::cout << "intrinsics RMS " << j["rms_px"] << " px from " << j["used"] << " images"
            << std::endl;
}

TEST(Cli, IntrinsicsErrorsAreClear) {
  const Outcome none = run({"intrinsics", "--images", "/nonexistent/*.jpg", "--board", "9x6",
                            "--square", "25", "--out", "/tmp/x.yaml"});
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("no files match"), std::string::npos) << none.err;
  const Outcome board = run({"intrinsics", "--images", "/tmp/*.jpg", "--board", "nine", "--square",
                             "25", "--out", "/tmp/x.yaml"});
  EXPECT_EQ(board.code, 2);
  EXPECT_NE(board.err.find("--board 'nine'"), std::string::npos) << board.err;
  // Boards OpenCV cannot search (a side under 3), an int overflow, and a 12.6 GB grid: each a
  // clear error before any image is read (they crashed with cv::Exception, std::out_of_range
  // and bad_alloc).
  for (const std::string b : {"3x2", "2x2", "99999999999x6", "99999x99999", "65x6"}) {
    const Outcome o = run({"intrinsics", "--images", "/nonexistent/*.jpg", "--board", b, "--square",
                           "25", "--out", "/tmp/x.yaml"});
    EXPECT_EQ(o.code, 2) << b;
    EXPECT_NE(o.err.find("--board '" + b + "': expected inner corners as COLSxROWS, each 3 to 64"),
              std::string::npos)
        << o.err;
  }
}

TEST(Cli, HelpEverywhere) {
  for (const auto& args : std::vector<std::vector<std::string>>{{"--help"},
                                                                {"inspect", "--help"},
                                                                {"bench", "--help"},
                                                                {"bench", "dds", "--help"},
                                                                {"bench", "events", "--help"},
                                                                {"intrinsics", "--help"}}) {
    const Outcome o = run(args);
    EXPECT_EQ(o.code, 0) << args.back();
    EXPECT_NE(o.out.find("Usage"), std::string::npos) << o.out;
  }
  for (const std::string svc : {"health_monitor", "event_driver", "event_frames"}) {
    auto p = start({service_binary(svc), "--help"});
    EXPECT_EQ(p.wait(milliseconds(10000)), 0) << svc;
    EXPECT_NE(p.out().find("--config"), std::string::npos) << svc;
  }
}

}  // namespace
}  // namespace evfuse::it
