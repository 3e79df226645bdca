// `evfuse simulate` -> `evfuse calibrate --out` -> `evfuse calibrate --eval`, real binaries.
#include <chrono>
#include <fstream>

#include <gtest/gtest.h>

#include "helpers.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;

using CliRun = Outcome;

CliRun evfuse(const std::vector<std::string>& args, int timeout_ms) {
  return run_evfuse(args, milliseconds(timeout_ms));
}

TEST(Calibrate, SimulateCalibrateEvaluate) {
  TempDir tmp;
  const auto scene = (tmp.path / "scene").string();
  const CliRun sim =
      evfuse({"simulate", "--out", scene, "--seconds", "1", "--seed", "4", "--rgb-size", "960x600",
              "--event-size", "320x240", "--shake", "1", "--quiet"},
             60000);
  ASSERT_EQ(sim.code, 0) << sim.err;
  const auto out = (tmp.path / "calib.yaml").string();
  const auto cfg = tmp.write("half.yaml", [] {
    // The default file with DBSCAN radii halved for the half-size images.
    std::string text = read_text(kConfigDir + "/calibration_algorithm.yaml");
    const auto swap = [&](const std::string& from, const std::string& to) {
      const auto at = text.find(from);
      if (at != std::string::npos) text.replace(at, from.size(), to);
    };
    swap("eps_px: 12 ", "eps_px: 6  ");
    swap("eps_px: 30 ", "eps_px: 15 ");
    return text;
  }());
  const CliRun cal = evfuse({"calibrate", "--rgb", scene + "/rgb", "--rgb-timestamps",
                             scene + "/rgb_timestamps.csv", "--events", scene + "/events.raw",
                             "--out", out, "--config", cfg.string(), "--json", "--quiet"},
                            90000);
  ASSERT_EQ(cal.code, 0) << cal.err << cal.out;
  const auto j = last_json(cal.out);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["transform"].size(), 9u);
  EXPECT_GT(j["pairs_used"].get<int>(), 50);
  const std::string yaml = read_text(out);
  EXPECT_NE(yaml.find("status: ok"), std::string::npos);
  EXPECT_NE(yaml.find("transform: ["), std::string::npos);
  EXPECT_NE(yaml.find("reprojection_error_px:"), std::string::npos);

  const CliRun ev = evfuse(
      {"calibrate", "--out", out, "--eval", scene + "/calibration_gt.yaml", "--json"}, 10000);
  ASSERT_EQ(ev.code, 0) << ev.err;
  const auto e = last_json(ev.out);
  EXPECT_EQ(e["eval"]["kind"], "transform");
  EXPECT_LT(e["eval"]["mean_px"].get<double>(), 1.5);  // half-size RGB pixels

  // Manual point correspondences: points that the identity maps exactly give zero RMS.
  const auto points = tmp.write("points.yaml",
                                "points:\n  - {event: [0, 0], rgb: [0, 0]}\n"
                                "  - {event: [10, 0], rgb: [10, 0]}\n");
  const auto id = tmp.write("identity.yaml",
                            "transform: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
                            "event_width: 320\nevent_height: 240\n");
  const CliRun pe =
      evfuse({"calibrate", "--out", id.string(), "--eval", points.string(), "--json"}, 10000);
  ASSERT_EQ(pe.code, 0) << pe.err;
  EXPECT_DOUBLE_EQ(last_json(pe.out)["eval"]["rms_px"].get<double>(), 0.0);
}

TEST(Calibrate, BadInputsAndDegenerateRecordings) {
  TempDir tmp;
  const auto bad = tmp.write("bad.yaml", "calibration:\n  model: cubic\n");
  const CliRun r = evfuse({"calibrate", "--rgb", tmp.path.string(), "--events", "x.raw", "--out",
                           (tmp.path / "o.yaml").string(), "--config", bad.string()},
                          10000);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bad.yaml"), std::string::npos) << r.err;
  // A static scene (no moving objects, no shake): a status, no transform.
  const auto scene = (tmp.path / "static").string();
  ASSERT_EQ(evfuse({"simulate", "--out", scene, "--seconds", "0.3", "--objects", "0", "--standing",
                    "0", "--wiggle", "off", "--noise", "off", "--rgb-size", "480x300",
                    "--event-size", "160x120", "--quiet"},
                   30000)
                .code,
            0);
  const auto out = (tmp.path / "static.yaml").string();
  const CliRun s = evfuse(
      {"calibrate", "--rgb", scene + "/rgb", "--rgb-timestamps", scene + "/rgb_timestamps.csv",
       "--events", scene + "/events.raw", "--out", out, "--quiet"},
      30000);
  EXPECT_EQ(s.code, 3) << s.err;
  const std::string yaml = read_text(out);
  EXPECT_EQ(yaml.find("\ntransform:"), std::string::npos) << yaml;
  EXPECT_TRUE(yaml.find("status: no_events") != std::string::npos ||
              yaml.find("status: no_motion") != std::string::npos)
      << yaml;
  // A failed run never replaces a result that holds a transform: it goes beside it.
  const std::string good =
      "format: evfuse.calibration.v1\nmodel: homography\n"
      "transform: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n";
  std::ofstream(out) << good;
  const CliRun again = evfuse(
      {"calibrate", "--rgb", scene + "/rgb", "--rgb-timestamps", scene + "/rgb_timestamps.csv",
       "--events", scene + "/events.raw", "--out", out, "--quiet"},
      30000);
  EXPECT_EQ(again.code, 3) << again.err;
  EXPECT_EQ(read_text(out), good);
  EXPECT_NE(again.err.find("the previous result in " + out + " is kept"), std::string::npos)
      << again.err;
  const std::string failed = (tmp.path / "static.failed.yaml").string();
  EXPECT_NE(read_text(failed).find("status: no_"), std::string::npos);
  // --out is checked before the (long) run: a missing folder, a folder.
  const std::vector<std::string> bad_outs = {(tmp.path / "no/such/dir/x.yaml").string(),
                                             tmp.path.string()};
  for (const std::string& bad_out : bad_outs) {
    const CliRun b = evfuse(
        {"calibrate", "--rgb", scene + "/rgb", "--rgb-timestamps", scene + "/rgb_timestamps.csv",
         "--events", scene + "/events.raw", "--out", bad_out, "--quiet"},
        30000);
    EXPECT_EQ(b.code, 2) << bad_out;
    EXPECT_NE(b.err.find("evfuse calibrate: --out '" + bad_out + "'"), std::string::npos) << b.err;
  }
}

}  // namespace
}  // namespace evfuse::it
