// A service given a bad YAML file exits non-zero, before touching DDS, with one line naming
// the file, the line and the key.
#include "helpers.hpp"

namespace evfuse::it {
namespace {

std::string good_config() {
  std::string s = read_text(kConfigDir + "/health_monitor.yaml");
  const auto pos = s.find("../dds/evfuse_profiles.xml");
  return s.replace(pos, std::string("../dds/evfuse_profiles.xml").size(), kProfiles);
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

int line_of(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
}

struct Outcome {
  int code;
  std::string err;
};

Outcome run_with(const TempDir& dir, const std::string& text) {
  const auto file = dir.write("health_monitor.yaml", text);
  auto p = start({service_binary("health_monitor"), "--config", file.string(), "--run-for", "5"});
  const auto code = p.wait(std::chrono::milliseconds(10000));
  EXPECT_TRUE(code.has_value());
  return {code.value_or(-1), p.err()};
}

void expect_one_line(const Outcome& o, const std::string& expected) {
  EXPECT_EQ(o.code, 2);
  EXPECT_EQ(o.err, expected + "\n");
}

TEST(ConfigErrors, GoodConfigChecksOk) {
  TempDir dir;
  const auto file = dir.write("health_monitor.yaml", good_config());
  auto p = start({service_binary("health_monitor"), "--config", file.string(), "--check-config"});
  EXPECT_EQ(p.wait(std::chrono::milliseconds(10000)), 0) << p.err();
}

TEST(ConfigErrors, UnknownKey) {
  TempDir dir;
  const auto text =
      replace(good_config(), "  stale_after_s:", "  stale_afterr_s: 1\n  stale_after_s:");
  const auto o = run_with(dir, text);
  expect_one_line(o, (dir.path / "health_monitor.yaml").string() + ":" +
                         std::to_string(line_of(text, "stale_afterr_s")) +
                         ": key 'monitor.stale_afterr_s': unknown key (not a setting here)");
}

TEST(ConfigErrors, WrongType) {
  TempDir dir;
  const auto text = replace(good_config(), "report_period_s: 5.0", "report_period_s: often");
  const auto o = run_with(dir, text);
  expect_one_line(o, (dir.path / "health_monitor.yaml").string() + ":" +
                         std::to_string(line_of(text, "report_period_s")) +
                         ": key 'monitor.report_period_s': expected a number, got 'often'");
}

TEST(ConfigErrors, NegativeRate) {
  TempDir dir;
  const auto text = replace(good_config(), "health_rate_hz: 1.0", "health_rate_hz: -2");
  const auto o = run_with(dir, text);
  expect_one_line(o, (dir.path / "health_monitor.yaml").string() + ":" +
                         std::to_string(line_of(text, "health_rate_hz")) +
                         ": key 'service.health_rate_hz': expected a value in [0.01, 100], got -2");
}

TEST(ConfigErrors, MissingFile) {
  auto p = start({service_binary("health_monitor"), "--config", "/nonexistent/x.yaml"});
  EXPECT_EQ(p.wait(std::chrono::milliseconds(10000)), 2);
  EXPECT_EQ(p.err(), "/nonexistent/x.yaml: cannot open config file\n");
}

TEST(ConfigErrors, MissingConfigOptionIsAUsageError) {
  auto p = start({service_binary("health_monitor")});
  const auto code = p.wait(std::chrono::milliseconds(10000));
  ASSERT_TRUE(code.has_value());
  EXPECT_NE(*code, 0);
  EXPECT_EQ(*code, 2);
  EXPECT_NE(p.err().find("--config is required"), std::string::npos) << p.err();
}

// 1e10 s overflowed the nanosecond deadline, which then lay in the past: the service stopped at
// once. It is a usage error now, before anything starts.
TEST(ConfigErrors, RunForBeyondItsRangeIsAUsageError) {
  TempDir dir;
  const auto file = dir.write("m.yaml", good_config());
  for (const char* v : {"1e10", "-1"}) {
    auto p = start({service_binary("health_monitor"), "--config", file.string(), "--run-for", v});
    EXPECT_EQ(p.wait(std::chrono::milliseconds(10000)), 2) << v;
    EXPECT_NE(p.err().find("--run-for"), std::string::npos) << p.err();
  }
}

}  // namespace
}  // namespace evfuse::it
