#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "features.hpp"
#include "params.hpp"

namespace evfuse::rgb_capture {
namespace {

const std::string kDefaults = EVFUSE_SOURCE_DIR "/deploy/config/rgb_capture.yaml";

std::string read(const std::string& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

Result<Params> load_edited(const std::string& from, const std::string& to) {
  std::string s = read(kDefaults);
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  s.replace(pos, from.size(), to);
  const std::string rel = "../dds/evfuse_profiles.xml";
  s.replace(s.find(rel), rel.size(), EVFUSE_SOURCE_DIR "/deploy/dds/evfuse_profiles.xml");
  const auto path = std::filesystem::temp_directory_path() / "evfuse_rgb_capture_params.yaml";
  std::ofstream(path) << s;
  auto r = config::load<Params>(path);
  std::filesystem::remove(path);
  return r;
}

TEST(RgbCaptureParams, DefaultsDescribeTheBaslerCamera) {
  auto p = config::load<Params>(kDefaults);
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p->source, "aravis");
  EXPECT_EQ(p->camera.pixel_format, vision::PixelFormat::kBayerRG8);
  EXPECT_EQ(p->camera.roi, cv::Rect(0, 0, 1920, 1200));
  EXPECT_DOUBLE_EQ(p->camera.frame_rate_hz, 50.0);
  EXPECT_EQ(p->camera.trigger, TriggerMode::kFreeRun);
  EXPECT_EQ(p->camera.lost_after, std::chrono::seconds(1));
  EXPECT_TRUE(p->reconnect.wait_at_start);
  EXPECT_EQ(p->reconnect.max, std::chrono::seconds(8));
  EXPECT_EQ(p->output.topic, "evfuse/rgb/image");
}

TEST(RgbCaptureParams, ErrorsNameTheKeyAndWhatWasExpected) {
  const std::pair<std::string, std::string> cases[][2] = {
      {{"trigger: off", "trigger: maybe"},
       {"camera.trigger", "expected off, software or hardware"}},
      {{"on_missing_at_start: wait", "on_missing_at_start: later"},
       {"reconnect.on_missing_at_start", "expected wait or error"}},
      {{"roi: [0, 0, 1920, 1200]", "roi: [0, 0, 2048, 2048]"},
       {"camera.roi", "at most 1920 x 1200"}},
      {{"buffers: 8", "buffers: 1"}, {"camera.buffers", "expected a value in [2, 64]"}},
      {{"max_delay_s: 8.0", "max_delay_s: 0.1"}, {"reconnect.max_delay_s", "expected a value"}},
      {{"source: aravis", "source: files"}, {"files.path", "expected a video file or an image"}},
      {{"packet_size: 0 ", "packet_size: 0\n  packet_sise: 0 "},
       {"camera.packet_sise", "unknown key"}},
  };
  for (const auto& c : cases) {
    auto r = load_edited(c[0].first, c[0].second);
    ASSERT_FALSE(r) << c[0].second;
    EXPECT_NE(r.error().message.find("key '" + c[1].first + "'"), std::string::npos)
        << r.error().message;
    EXPECT_NE(r.error().message.find(c[1].second), std::string::npos) << r.error().message;
  }
}

TEST(FeatureNames, VendorNameFirstThenSfncThenNone) {
  const std::set<std::string_view> basler{"AcquisitionFrameRateAbs", "ExposureTimeAbs", "GainRaw",
                                          "AcquisitionFrameRateEnable"};
  const std::set<std::string_view> sfnc{"AcquisitionFrameRate", "ExposureTime", "Gain"};
  auto in = [](const std::set<std::string_view>& s) {
    return [&s](std::string_view n) { return s.count(n) > 0; };
  };
  EXPECT_EQ(resolve(Setting::kFrameRate, in(basler)), "AcquisitionFrameRateAbs");
  EXPECT_EQ(resolve(Setting::kExposure, in(basler)), "ExposureTimeAbs");
  EXPECT_EQ(resolve(Setting::kGain, in(basler)), "GainRaw");
  EXPECT_EQ(resolve(Setting::kFrameRateEnable, in(basler)), "AcquisitionFrameRateEnable");
  EXPECT_EQ(resolve(Setting::kFrameRate, in(sfnc)), "AcquisitionFrameRate");
  EXPECT_EQ(resolve(Setting::kExposure, in(sfnc)), "ExposureTime");
  EXPECT_EQ(resolve(Setting::kGain, in(sfnc)), "Gain");
  EXPECT_EQ(resolve(Setting::kFrameRateEnable, in(sfnc)), "");
}

}  // namespace
}  // namespace evfuse::rgb_capture
