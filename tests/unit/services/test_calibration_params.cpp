// calibration service adapters: deploy/config/calibration.yaml loads (with the algorithm
// settings of calibration_algorithm.yaml) and bad values name file:line:key
// (the time map and the conversions moved to tests/unit/core and tests/unit/wire).

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "deployed_config.hpp"
#include "evfuse/config/document.hpp"
#include "params.hpp"

namespace evfuse::calibration {
namespace {

const test::DeployedConfig<Params> kFile("calibration.yaml");

TEST(CalibrationParams, DeployedConfigLoads) {
  auto p = config::load<Params>(kFile.path());
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->algorithm_file, std::filesystem::path(kFile.dir()) / "calibration_algorithm.yaml");
  EXPECT_EQ(p->algorithm.model, geometry::TransformModel::kHomography);
  EXPECT_EQ(p->algorithm.event_edges.window, Microseconds(5000));
  EXPECT_EQ(p->input.rgb_topic, "evfuse/rgb/image");
  EXPECT_EQ(p->input.events_topic, "evfuse/events/packets");
  EXPECT_EQ(p->input.rgb_time_offset, Nanoseconds(0));
  EXPECT_EQ(p->schedule.mode, Mode::kOnce);
  EXPECT_EQ(p->schedule.window, std::chrono::seconds(4));
  EXPECT_DOUBLE_EQ(p->schedule.max_fps, 12.5);
  EXPECT_EQ(p->schedule.period, std::chrono::seconds(600));
  EXPECT_DOUBLE_EQ(p->max_error_px, 4.0);
  EXPECT_TRUE(p->monitor.enabled);
  EXPECT_EQ(p->monitor.frames, 4);
  EXPECT_DOUBLE_EQ(p->monitor.tolerance_px, 2.0);
  EXPECT_DOUBLE_EQ(p->monitor.drift_ratio, 0.7);
  EXPECT_EQ(p->monitor.confirm, 3);
  EXPECT_EQ(p->output.topic, "evfuse/calibration/extrinsic");
  EXPECT_TRUE(p->output.result_path.empty());
}

TEST(CalibrationParams, ResultPathIsRelativeToTheFileAndNeedsAnExistingFolder) {
  auto r = config::load<Params>(config::Document::parse(
      test::replace(kFile.text(), "result_path: \"\"", "result_path: latest.yaml"), "x.yaml",
      kFile.dir()));
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->output.result_path, std::filesystem::path(kFile.dir()) / "latest.yaml");
  EXPECT_EQ(kFile.error_of(
                test::replace(kFile.text(), "result_path: \"\"", "result_path: no/such/x.yaml")),
            "calibration.yaml:" + std::to_string(kFile.line_of("result_path: \"\"")) +
                ": key 'output.result_path': expected a file in an existing folder, got '" +
                kFile.dir() + "/no/such/x.yaml'");
}

TEST(CalibrationParams, ModesParse) {
  for (const auto& [text, mode] :
       {std::pair{"periodic", Mode::kPeriodic}, std::pair{"on_demand", Mode::kOnDemand}}) {
    auto r = config::load<Params>(config::Document::parse(
        test::replace(kFile.text(), "mode: once", std::string("mode: ") + text), "x.yaml",
        kFile.dir()));
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->schedule.mode, mode);
  }
}

TEST(CalibrationParams, BadValuesNameFileLineAndKey) {
  const std::string t = kFile.text();
  EXPECT_EQ(kFile.error_of(test::replace(t, "mode: once", "mode: sometimes")),
            "calibration.yaml:" + std::to_string(kFile.line_of("mode: once")) +
                ": key 'schedule.mode': expected once | periodic | on_demand, got 'sometimes'");
  EXPECT_EQ(kFile.error_of(test::replace(t, "window_s: 4.0", "window_s: 0.05")),
            "calibration.yaml:" + std::to_string(kFile.line_of("window_s: 4.0")) +
                ": key 'schedule.window_s': expected a value in [0.2, 60], got 0.05");
  EXPECT_EQ(kFile.error_of(test::replace(t, "drift_ratio: 0.7", "drift_ratio: 1.5")),
            "calibration.yaml:" + std::to_string(kFile.line_of("drift_ratio: 0.7")) +
                ": key 'monitor.drift_ratio': expected a value in [0.01, 0.99], got 1.5");
  EXPECT_NE(kFile.error_of(test::replace(t, "confirm: 3", "confirm: 3\n  confrim: 4"))
                .find("monitor.confrim"),
            std::string::npos);
  EXPECT_NE(kFile.error_of(test::replace(t, "max_error_px: 4.0", "max_error_px: wide"))
                .find("acceptance.max_error_px"),
            std::string::npos);
  const std::string periodic = test::replace(test::replace(t, "mode: once", "mode: periodic"),
                                             "period_s: 600", "period_s: 1");
  EXPECT_NE(
      kFile.error_of(periodic).find("'schedule.period_s': expected a period >= schedule.window_s"),
      std::string::npos);
}

TEST(CalibrationParams, AlgorithmFileErrorsNameThatFile) {
  const std::string t = kFile.text();
  const std::string missing =
      kFile.error_of(test::replace(t, "config: calibration_algorithm.yaml", "config: nope.yaml"));
  EXPECT_NE(missing.find("nope.yaml"), std::string::npos) << missing;
  // The algorithm file is strict too: a service file is not a valid algorithm file.
  const std::string wrong = kFile.error_of(
      test::replace(t, "config: calibration_algorithm.yaml", "config: calibration.yaml"));
  EXPECT_NE(wrong.find("calibration.yaml"), std::string::npos) << wrong;
}

// Both ranges allowed 60 s x 200 fps of 6.9 MB frames = 83 GB; the memory check refuses it on a
// machine with less than 166 GB, naming the key and the formula.
TEST(CalibrationParams, FrameBufferIsBoundedByMemory) {
  const std::string t = kFile.text();
  const std::string edited = test::replace(test::replace(t, "window_s: 4.0", "window_s: 60"),
                                           "max_fps: 12.5", "max_fps: 200");
  const std::string e = kFile.error_of(edited);
  if (static_cast<double>(config::physical_memory_bytes()) / 2 < 82.9e9) {
    EXPECT_EQ(e.rfind("calibration.yaml:" + std::to_string(kFile.line_of("window_s: 4.0")) +
                          ": key 'schedule.window_s': implies 82.9 GB (window_s x max_fps x 6.9 "
                          "MB per 1920x1200 BGR frame), more than half",
                      0),
              0U)
        << e;
  }
  EXPECT_EQ(kFile.error_of(t), "");
}

}  // namespace
}  // namespace evfuse::calibration
