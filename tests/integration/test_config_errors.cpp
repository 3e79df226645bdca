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

TEST(ConfigErrors, RealtimePriorityBeyondSchedFifo) {
  TempDir dir;
  const auto text = replace(good_config(), "  participant_profile: evfuse_local",
                            "  participant_profile: evfuse_local\n  realtime_priority: 100");
  const auto o = run_with(dir, text);
  expect_one_line(o, (dir.path / "health_monitor.yaml").string() + ":" +
                         std::to_string(line_of(text, "realtime_priority")) +
                         ": key 'dds.realtime_priority': expected a value in [0, 99], got 100");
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

Outcome check_config(const TempDir& dir, const std::string& text) {
  const auto file = dir.write("health_monitor.yaml", text);
  auto p = start({service_binary("health_monitor"), "--config", file.string(), "--check-config"});
  const auto code = p.wait(std::chrono::milliseconds(10000));
  return {code.value_or(-1), p.err()};
}

std::string last_line(const std::string& s) {
  const auto end = s.find_last_not_of('\n');
  const auto begin = s.rfind('\n', end);
  return s.substr(begin == std::string::npos ? 0 : begin + 1, end + 1 - (begin + 1));
}

// --check-config (systemd's ExecStartPre) refuses what would make the start fail: a broken,
// empty or directory profiles file, a missing participant or endpoint profile.
TEST(ConfigErrors, CheckConfigRefusesWhatTheStartWouldFailOn) {
  TempDir dir;
  const std::string text = good_config();
  const int line = line_of(text, "profiles_file:");
  const auto broken = dir.write("broken.xml", "<dds><profiles><participant profile_name=");
  const auto empty = dir.write("empty.xml", "");
  const auto no_endpoints = dir.write(
      "part.xml",
      "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\"><profiles>"
      "<participant profile_name=\"evfuse_local\"><rtps/></participant></profiles></dds>");
  std::filesystem::create_directories(dir.path / "folder.xml");
  for (const auto& [file, why] : std::vector<std::pair<std::filesystem::path, std::string>>{
           {broken, "Fast DDS rejected the XML profile file"},
           {empty, "Fast DDS rejected the XML profile file"},
           {dir.path / "folder.xml", "DDS profile file not found (or not a regular file)"},
           {no_endpoints, "no data_writer profile 'sensor_writer'"}}) {
    const auto o = check_config(dir, replace(text, kProfiles, file.string()));
    EXPECT_EQ(o.code, 2) << file;
    EXPECT_EQ(last_line(o.err), (dir.path / "health_monitor.yaml").string() + ":" +
                                    std::to_string(line) +
                                    ": key 'dds.profiles_file': " + file.string() + ": " + why);
  }
  const auto o = check_config(
      dir, replace(text, "participant_profile: evfuse_local", "participant_profile: evfuse_locl"));
  EXPECT_EQ(o.code, 2);
  EXPECT_EQ(last_line(o.err), (dir.path / "health_monitor.yaml").string() + ":" +
                                  std::to_string(line_of(text, "participant_profile:")) +
                                  ": key 'dds.participant_profile': " + kProfiles +
                                  ": no participant profile 'evfuse_locl'");
}

// A second process with the same service.name on the same domain exits 3 at once, naming the
// first; the first runs on untouched, and once it is gone the name is free again.
TEST(ConfigErrors, TwoInstancesOfOneNameAreRefused) {
  TempDir dir;
  const std::string name = "it_monitor_" + std::to_string(getpid());
  const auto file = dir.write("health_monitor.yaml",
                              replace(good_config(), "name: health_monitor", "name: " + name));
  auto first = start({service_binary("health_monitor"), "--config", file.string()});
  for (int i = 0; i < 100 && first.err().find("ready") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_NE(first.err().find("ready"), std::string::npos) << first.err();
  auto second = start({service_binary("health_monitor"), "--config", file.string()});
  EXPECT_EQ(second.wait(std::chrono::milliseconds(10000)), 3);
  EXPECT_NE(second.err().find("another instance named '" + name + "' runs on DDS domain 0 (pid " +
                              std::to_string(first.pid()) + ","),
            std::string::npos)
      << second.err();
  EXPECT_TRUE(first.running());
  first.signal(SIGTERM);
  EXPECT_EQ(first.wait(std::chrono::milliseconds(10000)), 0) << first.err();
  auto third =
      start({service_binary("health_monitor"), "--config", file.string(), "--run-for", "1"});
  EXPECT_EQ(third.wait(std::chrono::milliseconds(10000)), 0) << third.err();
}

// The health monitor's JSON-lines writer ignored write errors; now each lost line is an error on
// its own health sample and logged (its own samples arrive on evfuse/health too).
TEST(ConfigErrors, HealthLinesThatCannotBeWrittenAreCountedAndLogged) {
  TempDir dir;
  const std::string name = "it_full_" + std::to_string(getpid());
  const auto file =
      dir.write("health_monitor.yaml",
                replace(replace(good_config(), "name: health_monitor", "name: " + name),
                        "json_lines_path: \"\"", "json_lines_path: /dev/full"));
  auto p = start({service_binary("health_monitor"), "--config", file.string(), "--run-for", "4"});
  EXPECT_EQ(p.wait(std::chrono::milliseconds(15000)), 0) << p.err();
  EXPECT_NE(p.err().find("/dev/full: cannot append a health line (1 lost so far)"),
            std::string::npos)
      << p.err();
  EXPECT_NE(p.err().find("degraded: drops 0, errors "), std::string::npos) << p.err();
}

}  // namespace
}  // namespace evfuse::it
