// event_driver params: deploy/config/event_driver.yaml loads; time values that overflow, go
// negative or are in the wrong unit are refused with file:line:key.

#include <gtest/gtest.h>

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
  EXPECT_EQ(p->source.start_at.time_since_epoch().count(), 0);
}

TEST(EventDriverParams, TimeValuesAreBounded) {
  const std::string t = kFile.text();
  const std::string wait = "wait_for_subscribers_s: 5.0";
  EXPECT_EQ(kFile.error_of(test::replace(t, wait, "wait_for_subscribers_s: 1e300")),
            at(wait) +
                "'output.wait_for_subscribers_s': expected a number of seconds within "
                "+-4e9, got " +
                std::to_string(1e300));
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

}  // namespace
}  // namespace evfuse::event_driver
