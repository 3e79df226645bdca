#include <gtest/gtest.h>

#include "evfuse/config/common_params.hpp"
#include "evfuse/config/document.hpp"

namespace evfuse::config {
namespace {

struct Demo {
  double rate_hz = 0;
  int count = 0;
  std::string mode;
  std::vector<double> gains;
  Nanoseconds window{};
  bool enabled = false;

  static Demo from_yaml(const Node& root) {
    Demo d;
    const Node s = root.section("stream");
    d.rate_hz = s.get<double>("rate_hz");
    d.count = s.get<int>("count");
    d.mode = s.get<std::string>("mode");
    d.gains = s.get_list<double>("gains");
    d.window = s.get_seconds("window_s");
    d.enabled = root.get<bool>("enabled");
    return d;
  }
  Issues validate() const {
    Issues i;
    require_positive(i, "stream.rate_hz", rate_hz);
    require_one_of(i, "stream.mode", mode, {"fast", "slow"});
    return i;
  }
};

const char* kGood = R"(enabled: true
stream:
  rate_hz: 50
  count: 3
  mode: fast
  gains: [1, 2.5]
  window_s: 0.005
)";

Result<Demo> load_text(const std::string& text) {
  return load<Demo>(Document::parse(text, "demo.yaml"));
}

std::string error_of(const std::string& text) {
  auto r = load_text(text);
  EXPECT_FALSE(r.ok());
  return r.ok() ? "" : r.error().message;
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  s.replace(s.find(from), from.size(), to);
  return s;
}

TEST(ConfigDocument, ReadsTypedValues) {
  auto r = load_text(kGood);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_DOUBLE_EQ(r->rate_hz, 50.0);
  EXPECT_EQ(r->count, 3);
  EXPECT_EQ(r->mode, "fast");
  EXPECT_EQ(r->gains, (std::vector<double>{1.0, 2.5}));
  EXPECT_EQ(r->window, std::chrono::microseconds(5000));
  EXPECT_TRUE(r->enabled);
}

TEST(ConfigDocument, UnknownKeyNamesFileLineAndKey) {
  const auto e = error_of(replace(kGood, "  count: 3\n", "  count: 3\n  colour: red\n"));
  EXPECT_EQ(e, "demo.yaml:5: key 'stream.colour': unknown key (not a setting here)");
}

// yaml-cpp keeps the first of two equal keys silently; a second value is a typo or a merge slip.
TEST(ConfigDocument, DuplicateKeyNamesBothLines) {
  EXPECT_EQ(error_of(replace(kGood, "  count: 3\n", "  count: 3\n  count: 4\n")),
            "demo.yaml:5: key 'stream.count': given twice (first at line 4)");
  EXPECT_EQ(error_of(std::string(kGood) + "enabled: false\n"),
            "demo.yaml:8: key 'enabled': given twice (first at line 1)");
  EXPECT_EQ(error_of(std::string(kGood) + "stream:\n  rate_hz: 1\n"),
            "demo.yaml:8: key 'stream': given twice (first at line 2)");
}

TEST(ConfigDocument, SecondsBeyondTheNanosecondRangeAreRefused) {
  EXPECT_EQ(error_of(replace(kGood, "window_s: 0.005", "window_s: 1e300")),
            "demo.yaml:7: key 'stream.window_s': expected a number of seconds within +-4e9, got "
            "1e300");
  EXPECT_EQ(error_of(replace(kGood, "window_s: 0.005", "window_s: -5e9")),
            "demo.yaml:7: key 'stream.window_s': expected a number of seconds within +-4e9, got "
            "-5e9");
  EXPECT_EQ(error_of(replace(kGood, "window_s: 0.005", "window_s: abc")),
            "demo.yaml:7: key 'stream.window_s': expected a number, got 'abc'");
}

TEST(ConfigIssues, StartTimes) {
  Issues i;
  require_start_time(i, "a", Timestamp{});
  require_start_time(i, "b", CommonClock::now() + std::chrono::seconds(10));
  EXPECT_TRUE(i.empty());
  require_start_time(i, "c", CommonClock::now() - std::chrono::seconds(120));
  require_start_time(i, "d", from_wire_ns(1'000'000'000'000ULL * 1'000'000'000ULL / 1000));
  ASSERT_EQ(i.size(), 2U);
  EXPECT_EQ(i[0].key, "c");
  EXPECT_EQ(i[0].message.rfind("expected 0 (start now) or a Unix time within", 0), 0U);
}

TEST(ConfigDocument, UnknownTopLevelSection) {
  const auto e = error_of(std::string(kGood) + "extra:\n  a: 1\n");
  EXPECT_EQ(e, "demo.yaml:8: key 'extra': unknown key (not a setting here)");
}

TEST(ConfigDocument, WrongTypeNamesExpectedType) {
  EXPECT_EQ(error_of(replace(kGood, "rate_hz: 50", "rate_hz: fast")),
            "demo.yaml:3: key 'stream.rate_hz': expected a number, got 'fast'");
  EXPECT_EQ(error_of(replace(kGood, "count: 3", "count: 2.5")),
            "demo.yaml:4: key 'stream.count': expected an integer, got '2.5'");
  EXPECT_EQ(error_of(replace(kGood, "enabled: true", "enabled: maybe")),
            "demo.yaml:1: key 'enabled': expected a boolean (true/false), got 'maybe'");
  EXPECT_EQ(error_of(replace(kGood, "gains: [1, 2.5]", "gains: [1, x]")),
            "demo.yaml:6: key 'stream.gains': element 1: expected a number, got 'x'");
  EXPECT_EQ(error_of(replace(kGood, "gains: [1, 2.5]", "gains: 3")),
            "demo.yaml:6: key 'stream.gains': expected a list, got a scalar");
}

TEST(ConfigDocument, NegativeRateFailsValidationWithLine) {
  EXPECT_EQ(error_of(replace(kGood, "rate_hz: 50", "rate_hz: -5")),
            "demo.yaml:3: key 'stream.rate_hz': expected a value > 0, got -5");
}

TEST(ConfigDocument, EnumValueChecked) {
  EXPECT_EQ(error_of(replace(kGood, "mode: fast", "mode: warp")),
            "demo.yaml:5: key 'stream.mode': expected one of {fast, slow}, got 'warp'");
}

TEST(ConfigDocument, MissingKeyPointsAtItsSection) {
  EXPECT_EQ(error_of(replace(kGood, "  mode: fast\n", "")),
            "demo.yaml:2: key 'stream.mode': missing (required; see deploy/config/)");
}

TEST(ConfigDocument, SectionMustBeAMap) {
  EXPECT_EQ(error_of("enabled: true\nstream: 5\n"),
            "demo.yaml:2: key 'stream': expected a map of settings, got a scalar");
}

TEST(ConfigDocument, InvalidYamlNamesLine) {
  auto r = Document::parse("a: 1\nb: [1, 2\n", "bad.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message.rfind("bad.yaml:", 0), 0u) << r.error().message;
  EXPECT_NE(r.error().message.find("invalid YAML"), std::string::npos);
}

TEST(ConfigDocument, MissingFileIsAnError) {
  auto r = load<Demo>(std::filesystem::path("/nonexistent/evfuse.yaml"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "/nonexistent/evfuse.yaml: cannot open config file");
}

TEST(ConfigDocument, RelativePathsResolveAgainstTheFile) {
  auto doc = Document::parse("p: ../dds/x.xml\n", "cfg.yaml", "/etc/evfuse/config");
  ASSERT_TRUE(doc.ok());
  EXPECT_EQ(doc->root().get_path("p"), std::filesystem::path("/etc/evfuse/dds/x.xml"));
}

TEST(ConfigDocument, OutputPathsMayNotClimbOutOfTheirFolder) {
  auto doc = Document::parse(
      "a: reports/run.json\nb: ../../etc/passwd\nc: /var/lib/evfuse/x\n"
      "d: ''\ne: out/../../x\n",
      "cfg.yaml", "/etc/evfuse/config");
  ASSERT_TRUE(doc.ok());
  const Node r = doc->root();
  EXPECT_EQ(r.get_output_path("a"), std::filesystem::path("/etc/evfuse/config/reports/run.json"));
  EXPECT_EQ(r.get_output_path("c"), std::filesystem::path("/var/lib/evfuse/x"));
  EXPECT_EQ(r.get_output_path("d"), std::filesystem::path());
  for (const char* key : {"b", "e"}) {
    try {
      r.get_output_path(key);
      ADD_FAILURE() << key << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("expected an output path without '..'"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(CommonSections, ServiceNamesAreSafeForLogsAndLockFiles) {
  for (const std::string& bad :
       std::vector<std::string>{"ev\x1b[31mil", "a b", "../x", "-x", std::string(65, 'a'), "a/b"}) {
    ServiceSection s{bad, "info", 1, std::chrono::seconds(1)};
    Issues issues;
    s.validate(issues, "service");
    ASSERT_EQ(issues.size(), 1u) << bad;
    EXPECT_EQ(issues[0].key, "service.name");
  }
  for (const std::string& good :
       std::vector<std::string>{"event_frames", "rsu-3.event_frames", std::string(64, 'a')}) {
    ServiceSection s{good, "info", 1, std::chrono::seconds(1)};
    Issues issues;
    s.validate(issues, "service");
    EXPECT_TRUE(issues.empty()) << good;
  }
}

TEST(ConfigIssues, MemoryImpliedBySettingsIsBoundedByThisMachine) {
  const double ram = static_cast<double>(physical_memory_bytes());
  ASSERT_GT(ram, 0);
  Issues issues;
  require_memory(issues, "k.small", ram / 4, "a quarter");
  EXPECT_TRUE(issues.empty());
  require_memory(issues, "k.big", ram, "all of it");
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].key, "k.big");
  EXPECT_NE(issues[0].message.find("(all of it), more than half of this machine's"),
            std::string::npos)
      << issues[0].message;
}

TEST(CommonSections, ServiceSectionValidation) {
  auto doc = Document::parse("name: ''\nlog_level: loud\nhealth_rate_hz: -1\n", "s.yaml");
  ASSERT_TRUE(doc.ok());
  const ServiceSection s = ServiceSection::from_yaml(doc->root());
  Issues issues;
  s.validate(issues, "service");
  ASSERT_EQ(issues.size(), 3u);
  EXPECT_EQ(issues[0].key, "service.name");
  EXPECT_EQ(issues[1].key, "service.log_level");
  EXPECT_EQ(issues[2].key, "service.health_rate_hz");
}

TEST(ConfigDocument, ListsOfLists) {
  auto doc =
      Document::parse("a: [[1, 2], [3, 4, 5], []]\nb: []\nc: [1, 2]\nd: [[1, x]]\n", "lists.yaml");
  ASSERT_TRUE(doc.ok());
  const Node root = doc.value().root();
  EXPECT_EQ(root.get_lists<int>("a"), (std::vector<std::vector<int>>{{1, 2}, {3, 4, 5}, {}}));
  EXPECT_TRUE(root.get_lists<double>("b").empty());
  try {
    (void)root.get_lists<int>("c");
    ADD_FAILURE() << "a flat list read as a list of lists";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "lists.yaml:3: key 'c': element 0: expected a list, got a scalar");
  }
  try {
    (void)root.get_lists<int>("d");
    ADD_FAILURE() << "a string read as an integer";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "lists.yaml:4: key 'd': element 0.1: expected an integer, got 'x'");
  }
}

}  // namespace
}  // namespace evfuse::config
