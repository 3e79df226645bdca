// calibration service adapters: deploy/config/calibration_service.yaml loads (with the algorithm
// settings of calibration.yaml), bad values name file:line:key, the event-time map is exact for
// replays at any speed, and results convert to ExtrinsicCalibration.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "conversion.hpp"
#include "deployed_config.hpp"
#include "evfuse/config/document.hpp"
#include "params.hpp"
#include "time_map.hpp"

namespace evfuse::calibration {
namespace {

const test::DeployedConfig<Params> kFile("calibration_service.yaml");

TEST(CalibrationParams, DeployedConfigLoads) {
  auto p = config::load<Params>(kFile.path());
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->algorithm_file, std::filesystem::path(kFile.dir()) / "calibration.yaml");
  EXPECT_EQ(p->algorithm.model, calib::Model::kHomography);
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
            "calibration_service.yaml:" + std::to_string(kFile.line_of("result_path: \"\"")) +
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
            "calibration_service.yaml:" + std::to_string(kFile.line_of("mode: once")) +
                ": key 'schedule.mode': expected once | periodic | on_demand, got 'sometimes'");
  EXPECT_EQ(kFile.error_of(test::replace(t, "window_s: 4.0", "window_s: 0.05")),
            "calibration_service.yaml:" + std::to_string(kFile.line_of("window_s: 4.0")) +
                ": key 'schedule.window_s': expected a value in [0.2, 60], got 0.05");
  EXPECT_EQ(kFile.error_of(test::replace(t, "drift_ratio: 0.7", "drift_ratio: 1.5")),
            "calibration_service.yaml:" + std::to_string(kFile.line_of("drift_ratio: 0.7")) +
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
      kFile.error_of(test::replace(t, "config: calibration.yaml", "config: nope.yaml"));
  EXPECT_NE(missing.find("nope.yaml"), std::string::npos) << missing;
  // The algorithm file is strict too: a service file is not a valid algorithm file.
  const std::string wrong = kFile.error_of(
      test::replace(t, "config: calibration.yaml", "config: calibration_service.yaml"));
  EXPECT_NE(wrong.find("calibration_service.yaml"), std::string::npos) << wrong;
}

TEST(TimeMap, InterpolatesAndExtrapolatesAtTheReplaySpeed) {
  TimeMap map(Microseconds(100'000));
  EXPECT_FALSE(map.to_sensor(5).has_value());
  // Replay at speed 0.25: 1 ms of sensor time every 4 ms on the common clock.
  const std::uint64_t origin = 1'000'000'000'000ULL;
  for (int i = 0; i <= 3000; ++i) {
    map.add(origin + static_cast<std::uint64_t>(i) * 4'000'000ULL, Microseconds(i * 1000));
  }
  EXPECT_EQ(map.newest_stamp(), origin + 3000ULL * 4'000'000ULL);
  EXPECT_EQ(*map.to_sensor(origin + 1'234'000'000ULL), Microseconds(308'500));
  EXPECT_EQ(*map.to_sensor(origin + 12'004'000'000ULL), Microseconds(3'001'000));  // after newest
  EXPECT_EQ(*map.to_sensor(origin - 4'000'000ULL), Microseconds(-1000));           // before first
  map.add(origin, Microseconds(5));                                                // older: ignored
  EXPECT_EQ(*map.to_sensor(origin), Microseconds(0));
  map.reset();
  EXPECT_FALSE(map.to_sensor(origin).has_value());
}

TEST(TimeMap, OnePacketMapsAtRealTime) {
  TimeMap map;
  map.add(10'000'000, Microseconds(500));
  EXPECT_EQ(*map.to_sensor(12'000'000), Microseconds(2500));
}

TEST(CalibrationConversion, ResultToMessage) {
  calib::CalibrationResult r;
  r.status = calib::CalibStatus::kOk;
  r.transform = calib::Mat3(1.5, 0.1, 20, -0.1, 1.4, 30, 1e-5, 2e-5, 1);
  r.reprojection_error_px = 1.25;
  r.pairs_used = 321;
  r.refined = true;
  msg::SampleHeader h;
  h.stamp_ns(77);
  h.seq(3);
  h.sensor_id(9);
  msg::ExtrinsicCalibration m;
  to_msg(r, {640, 480}, {960, 600}, h, m);
  for (int k = 0; k < 9; ++k)
    EXPECT_EQ(m.transform()[static_cast<std::size_t>(k)], r.transform.val[k]);
  EXPECT_EQ(m.status(), EVFUSE_CALIB_STATUS_REFINED);
  EXPECT_EQ(m.inliers(), 321u);
  EXPECT_DOUBLE_EQ(m.reprojection_error_px(), 1.25);
  EXPECT_EQ(m.header().stamp_ns(), 77u);
  EXPECT_EQ(m.header().seq(), 3u);
  EXPECT_EQ(m.event_width(), 640u);
  EXPECT_EQ(m.rgb_height(), 600u);
  r.refined = false;
  to_msg(r, {640, 480}, {960, 600}, h, m);
  EXPECT_EQ(m.status(), EVFUSE_CALIB_STATUS_COARSE);
}

TEST(CalibrationConversion, ImageCopiesRowsAndRejectsOtherEncodings) {
  auto img = std::make_unique<msg::Image>();
  img->width(3);
  img->height(2);
  img->step(12);  // padded rows
  img->encoding(EVFUSE_ENCODING_BGR8);
  img->data_size(24);
  for (std::size_t i = 0; i < 24; ++i) img->data()[i] = static_cast<std::uint8_t>(i);
  cv::Mat out;
  ASSERT_TRUE(from_msg(*img, out));
  ASSERT_EQ(out.type(), CV_8UC3);
  EXPECT_EQ(out.at<cv::Vec3b>(1, 2), cv::Vec3b(18, 19, 20));
  img->encoding(EVFUSE_ENCODING_BAYER_RG8);
  EXPECT_FALSE(from_msg(*img, out));
  img->encoding(EVFUSE_ENCODING_MONO8);
  img->data_size(20);  // shorter than step * height
  EXPECT_FALSE(from_msg(*img, out));
}

}  // namespace
}  // namespace evfuse::calibration
