// event_driver params: deploy/config/event_driver.yaml loads; time values that overflow, go
// negative or are in the wrong unit are refused with file:line:key.

#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "deployed_config.hpp"
#include "evfuse/config/document.hpp"
#include "params.hpp"

namespace evfuse::event_driver {
namespace {

const test::DeployedConfig<Params> kFile("event_driver.yaml");

std::string at(const std::string& line_text) {
  return "event_driver.yaml:" + std::to_string(kFile.line_of(line_text)) + ": key ";
}

TEST(EventDriverParams, DeployedConfigLoads) {
  auto p = config::load<Params>(kFile.path());
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p->output.wait_for_subscribers, std::chrono::seconds(5));
  EXPECT_EQ(p->output.recreate_writer_after, std::chrono::milliseconds(500));
  const std::string rw = "recreate_writer_after_s: 0.5";
  EXPECT_EQ(kFile.error_of(test::replace(kFile.text(), rw, "recreate_writer_after_s: 61")),
            at(rw) + "'output.recreate_writer_after_s': expected a value in [0, 60], got 61");
  EXPECT_EQ(p->source.start_at.time_since_epoch().count(), 0);
}

TEST(EventDriverParams, TimeValuesAreBounded) {
  const std::string t = kFile.text();
  const std::string wait = "wait_for_subscribers_s: 5.0";
  EXPECT_EQ(kFile.error_of(test::replace(t, wait, "wait_for_subscribers_s: 1e300")),
            at(wait) +
                "'output.wait_for_subscribers_s': expected a number of seconds within "
                "+-4e9, got 1e300");
  EXPECT_EQ(kFile.error_of(test::replace(t, wait, "wait_for_subscribers_s: -1")),
            at(wait) + "'output.wait_for_subscribers_s': expected a value in [0, 3600], got -1");
  EXPECT_EQ(kFile.error_of(test::replace(t, wait, "wait_for_subscribers_s: 86400")),
            at(wait) + "'output.wait_for_subscribers_s': expected a value in [0, 3600], got 86400");
  const std::string start = "start_at_unix_s: 0 ";
  for (const std::string bad : {"1e12", "1000000", "1e300"}) {
    const std::string e = kFile.error_of(test::replace(t, start, "start_at_unix_s: " + bad + " "));
    EXPECT_EQ(e.rfind(at(start) + "'source.start_at_unix_s': expected ", 0), 0U)
        << bad << ": " << e;
  }
  const double soon =
      std::chrono::duration<double>(CommonClock::now().time_since_epoch()).count() + 5;
  EXPECT_EQ(
      kFile.error_of(test::replace(t, start, "start_at_unix_s: " + std::to_string(soon) + " ")),
      "");
}

Params deployed_with_source(const std::filesystem::path& source) {
  const std::string t = kFile.text();
  const std::string from = "../../../shared/data/events/gen3_640x480.evt2.raw";
  auto p = config::load<Params>(
      config::Document::parse(test::replace(t, from, source.string()), "x.yaml", kFile.dir()));
  EXPECT_TRUE(p.ok()) << p.error().message;
  return p.value();
}

// --check-config opens the source as a start would: a FIFO (open() would block past SIGTERM), a
// folder, a file of an unknown format or geometry are refused with the key; the real one passes.
TEST(EventDriverParams, PreflightOpensTheSource) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("evfuse-pf-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  std::ofstream(dir / "evt99.raw") << "% evt 9.9\n% end\n";
  std::ofstream(dir / "huge.raw") << "% evt 3.0\n% geometry 99999x99999\n% end\n";
  auto issue = [](const Params& p) {
    const auto i = p.preflight();
    return i.empty() ? std::string("ok") : i.front().key + ": " + i.front().message;
  };
  EXPECT_EQ(issue(deployed_with_source(dir / "fifo")),
            "source.path: event file " + (dir / "fifo").string() +
                ": is a FIFO; expected a regular recording file");
  EXPECT_EQ(issue(deployed_with_source(dir)), "source.path: event file " + dir.string() +
                                                  ": is a directory; expected a regular "
                                                  "recording file");
  EXPECT_EQ(issue(deployed_with_source(dir / "evt99.raw")),
            "source.path: event file " + (dir / "evt99.raw").string() +
                ": format unknown (header field 'evt 9.9': unknown event format (expected 2.0, "
                "2.1 or 3.0), extension not recognised); pass a format (evt2, evt21, evt3, dat, "
                "text)");
  EXPECT_EQ(issue(deployed_with_source(dir / "huge.raw")),
            "source.path: " + (dir / "huge.raw").string() +
                ": header field 'geometry 99999x99999': not a sensor size (WxH, 1..65535 px per "
                "side); set the geometry in the config");
  if (std::filesystem::exists(kFile.dir() + "/../../../shared/data/events/gen3_640x480.evt2.raw")) {
    EXPECT_EQ(issue(config::load<Params>(kFile.path()).value()), "ok");
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace evfuse::event_driver
