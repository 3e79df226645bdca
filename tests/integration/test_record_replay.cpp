// Recording and replay over real Fast DDS between separate processes: sample_publisher publishes
// deterministic samples of every evfuse type; `evfuse record` (and the evfuse-recorder service)
// writes MCAP; the file is checked by evfuse's reader and by the independent npm readers
// (tests/mcap_check), replayed with `evfuse replay` into a second recording (payload-equal,
// same timing), exported, cut off by SIGKILL and recovered; `evfuse listen` consumes objects.
#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "evfuse/io/mcap.hpp"
#include "helpers.hpp"

namespace evfuse::it {
namespace {

namespace fs = std::filesystem;
namespace mcap = io::mcap;
using std::chrono::milliseconds;

const std::string kPublisher = EVFUSE_BINARY_DIR "/tests/integration/sample_publisher";
const fs::path kChecker = EVFUSE_SOURCE_DIR "/tests/mcap_check";

std::vector<std::string> topics_of(const std::string& prefix) {
  return {prefix + "/rgb/image:Image",
          prefix + "/events/packets:EventPacket",
          prefix + "/events/triggers:TriggerPacket",
          prefix + "/detections/rgb:DetectionList",
          prefix + "/fusion/objects:FusedObjectList",
          prefix + "/calibration/extrinsic:ExtrinsicCalibration",
          prefix + "/health:ServiceHealth"};
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& t : v) s += (s.empty() ? "" : ",") + t;
  return s;
}

Subprocess publisher(const std::string& prefix, const fs::path& expect, int count,
                     double rate = 20) {
  return start({kPublisher, "--prefix", prefix, "--profiles", kProfiles, "--expect",
                expect.string(), "--count", std::to_string(count), "--rate", std::to_string(rate)});
}

Subprocess recorder(const std::vector<std::string>& topics, const fs::path& out) {
  // Real-time DDS threads stamp the log times (refused without CAP_SYS_NICE: a warning).
  return start({kEvfuse, "record", "--topics", joined(topics), "--out", out.string(), "--profiles",
                kProfiles, "--progress", "0", "--rt-priority", "5"});
}

/// @brief Records `count` samples per type published under `prefix` into `out`.
void record_samples(const std::string& prefix, const fs::path& out, const fs::path& expect,
                    int count) {
  auto rec = recorder(topics_of(prefix), out);
  std::this_thread::sleep_for(milliseconds(500));
  auto pub = publisher(prefix, expect, count);
  ASSERT_EQ(pub.wait(milliseconds(60000)), 0) << pub.err();
  std::this_thread::sleep_for(milliseconds(300));
  rec.signal(SIGINT);
  ASSERT_EQ(rec.wait(milliseconds(20000)), 0) << rec.err();
}

struct Msg {
  std::string topic;
  std::uint32_t sequence;
  Timestamp log_time, publish_time;
  std::vector<std::byte> data;
};

std::vector<Msg> read_all(const fs::path& file) {
  auto r = mcap::Reader::open(file);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  std::vector<Msg> out;
  if (!r) return out;
  auto n = r->read({}, [&](const mcap::MessageRecord& m) {
    out.push_back(
        {m.channel->topic, m.sequence, m.log_time, m.publish_time, {m.data.begin(), m.data.end()}});
    return true;
  });
  EXPECT_TRUE(n.ok());
  return out;
}

std::map<std::string, std::uint64_t> counts(const mcap::FileInfo& info) {
  std::map<std::string, std::uint64_t> c;
  for (const auto& [id, ch] : info.channels) c[ch.channel.topic] = ch.messages;
  return c;
}

TEST(RecordReplay, EveryTypeIsRecordedAndReadByTheIndependentReaders) {
  TempDir dir;
  const std::string prefix = unique("rec");
  record_samples(prefix, dir.path / "a.mcap", dir.path / "expect.json", 10);
  auto r = mcap::Reader::open(dir.path / "a.mcap");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->info().has_summary);
  EXPECT_FALSE(r->info().truncated);
  EXPECT_EQ(r->info().compressions, std::set<std::string>{"zstd"});
  const auto c = counts(r->info());
  ASSERT_EQ(c.size(), 7u);
  for (const auto& [topic, n] : c) EXPECT_EQ(n, 10u) << topic;
  for (const auto& [id, s] : r->info().schemas) EXPECT_EQ(s.encoding, "omgidl") << s.name;

  ASSERT_TRUE(fs::exists(kChecker / "node_modules"))
      << "the independent MCAP readers are not installed: npm ci --prefix " << kChecker;
  auto node =
      start({"/usr/bin/node", (kChecker / "check.mjs").string(), (dir.path / "a.mcap").string(),
             "--expect", (dir.path / "expect.json").string()});
  ASSERT_EQ(node.wait(milliseconds(120000)), 0) << node.out() << node.err();
  const auto report = nlohmann::json::parse(node.out());
  EXPECT_TRUE(report["ok"].get<bool>());
  EXPECT_EQ(report["channels"].size(), 7u);
  for (const auto& [topic, ch] : report["channels"].items()) {
    EXPECT_EQ(ch["stream_messages"], 10) << topic;
    EXPECT_EQ(ch["indexed_messages"], 10) << topic;
  }
}

TEST(RecordReplay, ReplayedIntoASecondRecordingIsPayloadEqualWithTheSameTiming) {
  TempDir dir;
  const std::string prefix = unique("rr");
  record_samples(prefix, dir.path / "a.mcap", dir.path / "expect.json", 20);
  auto rec = recorder(topics_of(prefix), dir.path / "b.mcap");
  auto replay = start({kEvfuse, "replay", (dir.path / "a.mcap").string(), "--profiles", kProfiles,
                       "--wait-for-subscribers", "15", "--json", "-q", "--spin-ms", "1",
                       "--rt-priority", "10"});
  ASSERT_EQ(replay.wait(milliseconds(60000)), 0) << replay.err();
  const auto rep = nlohmann::json::parse(replay.out());
  EXPECT_EQ(rep["published"], 140);
  EXPECT_EQ(rep["failed"], 0);
  std::this_thread::sleep_for(milliseconds(500));
  rec.signal(SIGINT);
  ASSERT_EQ(rec.wait(milliseconds(20000)), 0) << rec.err();

  const auto a = read_all(dir.path / "a.mcap"), b = read_all(dir.path / "b.mcap");
  ASSERT_EQ(a.size(), 140u);
  ASSERT_EQ(b.size(), a.size());
  std::map<std::string, std::vector<const Msg*>> by_a, by_b;
  for (const auto& m : a) by_a[m.topic].push_back(&m);
  for (const auto& m : b) by_b[m.topic].push_back(&m);
  std::vector<double> deviation_ms;
  for (const auto& [topic, ms] : by_a) {
    ASSERT_EQ(by_b[topic].size(), ms.size()) << topic;
    for (std::size_t i = 0; i < ms.size(); ++i) {
      const Msg& x = *ms[i];
      const Msg& y = *by_b[topic][i];
      EXPECT_EQ(x.data, y.data) << topic << " #" << i;
      EXPECT_EQ(x.publish_time, y.publish_time) << topic << " #" << i;
      EXPECT_EQ(x.sequence, y.sequence) << topic << " #" << i;
      const auto da = x.log_time - a.front().log_time, db = y.log_time - b.front().log_time;
      deviation_ms.push_back(std::chrono::duration<double, std::milli>(db - da).count());
    }
  }
  // The replay starts at an arbitrary instant: offsets are taken from the median offset.
  std::vector<double> sorted = deviation_ms;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (double& d : deviation_ms) d = std::abs(d - median);
  std::sort(deviation_ms.begin(), deviation_ms.end());
  const double p50 = deviation_ms[deviation_ms.size() / 2];
  const double p95 = deviation_ms[deviation_ms.size() * 95 / 100];
  std::cout << "replay timing deviation from the recording: p50 " << p50 << " ms, p95 " << p95
            << " ms, max " << deviation_ms.back() << " ms; the replay's own lateness p50 "
            << rep.value("lateness_p50_ms", -1.0) << " ms, p95 "
            << rep.value("lateness_p95_ms", -1.0) << " ms, max "
            << rep.value("max_lateness_ms", -1.0) << " ms"
            << (rep.value("realtime", false) ? " (SCHED_FIFO)" : " (normal scheduling)") << "\n";
  // Idle machine (README): deviation p50 ~0.1 ms, p95 0.2-1.3 ms; the suite runs two tests at once.
  EXPECT_LE(p50, 3.0);
  EXPECT_LE(p95, 15.0);
  EXPECT_LE(rep.value("lateness_p50_ms", 99.0), 2.0);
  EXPECT_LE(rep.value("lateness_p95_ms", 99.0), 10.0);
}

TEST(RecordReplay, ReplaySelectsRemapsCutsScalesAndLoops) {
  TempDir dir;
  const std::string prefix = unique("sel"), other = unique("sel2");
  record_samples(prefix, dir.path / "a.mcap", dir.path / "expect.json", 20);  // 20 Hz, ~1 s
  // One topic, remapped, from 0.25 s for 0.5 s of recorded time, at twice the speed.
  // (fused objects: a reliable topic, so the count is exact)
  auto rec = recorder(
      {other + "/fusion/objects:FusedObjectList", prefix + "/fusion/objects:FusedObjectList"},
      dir.path / "b.mcap");
  auto replay =
      start({kEvfuse, "replay", (dir.path / "a.mcap").string(), "--profiles", kProfiles, "--topics",
             prefix + "/fusion/objects", "--remap",
             prefix + "/fusion/objects=" + other + "/fusion/objects", "--start", "0.25",
             "--duration", "0.5", "--rate", "2", "--wait-for-subscribers", "15", "--json", "-q"});
  ASSERT_EQ(replay.wait(milliseconds(60000)), 0) << replay.err();
  const auto rep = nlohmann::json::parse(replay.out());
  std::this_thread::sleep_for(milliseconds(500));
  rec.signal(SIGINT);
  ASSERT_EQ(rec.wait(milliseconds(20000)), 0) << rec.err();
  const auto b = read_all(dir.path / "b.mcap");
  ASSERT_GE(b.size(), 9u);  // 0.5 s at 20 Hz: 10 samples (a boundary may fall either side)
  ASSERT_LE(b.size(), 11u);
  EXPECT_EQ(rep["published"], b.size());
  EXPECT_EQ(rep["topics"].size(), 1u);
  for (const auto& m : b) EXPECT_EQ(m.topic, other + "/fusion/objects");
  const double span_ms =
      std::chrono::duration<double, std::milli>(b.back().log_time - b.front().log_time).count();
  EXPECT_NEAR(span_ms, (static_cast<double>(b.size()) - 1) * 50 / 2, 15);  // 50 ms gaps / 2
  EXPECT_GE(b.front().sequence, 4u);  // the first 0.25 s (5 samples) skipped
  EXPECT_LE(b.front().sequence, 6u);

  // --loop: the recording again and again until SIGINT.
  auto loop =
      start({kEvfuse, "replay", (dir.path / "a.mcap").string(), "--profiles", kProfiles, "--topics",
             prefix + "/fusion/objects", "--rate", "4", "--loop", "--json", "-q"});
  std::this_thread::sleep_for(milliseconds(2500));
  loop.signal(SIGINT);
  ASSERT_EQ(loop.wait(milliseconds(20000)), 0) << loop.err();
  const auto lr = nlohmann::json::parse(loop.out());
  EXPECT_GE(lr["loops"].get<int>(), 2);
  EXPECT_TRUE(lr["stopped"].get<bool>());
  EXPECT_GT(lr["published"].get<int>(), 40);
}

TEST(RecordReplay, KilledRecorderServiceLeavesAReadableFileThatRecovers) {
  TempDir dir;
  const std::string prefix = unique("kill");
  std::string yaml = read_text(kConfigDir + "/recorder.yaml");
  yaml = replace_once(yaml, "name: recorder ", "name: rec_kill_" + std::to_string(getpid()) + " ");
  yaml = replace_once(yaml, "profiles_file: ../dds/evfuse_profiles.xml",
                      "profiles_file: " + kProfiles);
  std::string topics = "[";
  for (const auto& t : topics_of(prefix)) topics += (topics.size() > 1 ? ", \"" : "\"") + t + "\"";
  yaml = replace_once(yaml, "topics: []", "topics: " + topics + "]");
  yaml = replace_once(yaml, "path: /var/lib/evfuse/recordings/evfuse.mcap",
                      "path: " + (dir.path / "k.mcap").string());
  yaml = replace_once(yaml, "timestamped: true", "timestamped: false");
  yaml = replace_once(yaml, "chunk_bytes: 4194304", "chunk_bytes: 65536");
  auto rec = start({service_binary("recorder"), "--config", dir.write("rec.yaml", yaml).string()});
  std::this_thread::sleep_for(milliseconds(800));
  auto pub = publisher(prefix, dir.path / "expect.json", 60);
  std::this_thread::sleep_for(milliseconds(2500));
  rec.signal(SIGKILL);
  ASSERT_EQ(rec.wait(milliseconds(5000)), 128 + SIGKILL);
  pub.wait(milliseconds(30000));

  auto r = mcap::Reader::open(dir.path / "k.mcap");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->info().truncated);
  EXPECT_FALSE(r->info().has_summary);
  const std::uint64_t readable = read_all(dir.path / "k.mcap").size();
  EXPECT_GT(readable, 7u * 10);  // ~2 s of 20 Hz on 7 topics, less the open chunk
  EXPECT_LT(readable, 7u * 60);
  EXPECT_EQ(readable, r->info().messages);

  const auto out = run_evfuse({"mcap", "recover", (dir.path / "k.mcap").string(),
                               (dir.path / "fixed.mcap").string(), "--json"});
  ASSERT_EQ(out.code, 0) << out.err;
  EXPECT_EQ(nlohmann::json::parse(out.out)["messages"], readable);
  const auto info = run_evfuse({"mcap", "info", (dir.path / "fixed.mcap").string(), "--json"});
  ASSERT_EQ(info.code, 0) << info.err;
  const auto j = nlohmann::json::parse(info.out);
  EXPECT_TRUE(j["has_summary"].get<bool>());
  EXPECT_FALSE(j["truncated"].get<bool>());
  EXPECT_EQ(j["messages"], readable);
}

TEST(RecordReplay, ExportsFramesEventsAndObjects) {
  TempDir dir;
  const std::string prefix = unique("exp");
  record_samples(prefix, dir.path / "a.mcap", dir.path / "expect.json", 10);
  const auto file = (dir.path / "a.mcap").string();
  auto images = run_evfuse({"mcap", "export", file, "--topic", prefix + "/rgb/image", "--out",
                            (dir.path / "img").string(), "--json"});
  ASSERT_EQ(images.code, 0) << images.err;
  EXPECT_EQ(nlohmann::json::parse(images.out)["messages"], 10);
  EXPECT_TRUE(fs::exists(dir.path / "img" / "000009.png"));
  EXPECT_EQ(std::count(std::istreambuf_iterator<char>(
                           std::ifstream(dir.path / "img" / "timestamps.csv").rdbuf()),
                       std::istreambuf_iterator<char>(), '\n'),
            11);
  // Every sample i shares one header stamp across topics and packet i starts at sensor time
  // i * 1000 us: on the packets' sensor clock, image i is at exactly i * 1000 us.
  auto sensor = run_evfuse({"mcap", "export", file, "--topic", prefix + "/rgb/image", "--out",
                            (dir.path / "img_sensor").string(), "--sensor-clock",
                            prefix + "/events/packets", "--json"});
  ASSERT_EQ(sensor.code, 0) << sensor.err;
  EXPECT_EQ(nlohmann::json::parse(sensor.out)["unmapped"], 0);
  std::string expected_csv = "frame,t_us\n";
  for (int i = 0; i < 10; ++i) {
    char row[48];
    std::snprintf(row, sizeof row, "%06d.png,%d\n", i, i * 1000);
    expected_csv += row;
  }
  EXPECT_EQ(read_text(dir.path / "img_sensor" / "timestamps.csv"), expected_csv);
  auto not_images =
      run_evfuse({"mcap", "export", file, "--topic", prefix + "/health", "--out",
                  (dir.path / "x").string(), "--sensor-clock", prefix + "/events/packets"});
  EXPECT_EQ(not_images.code, 2);
  EXPECT_NE(not_images.err.find("--sensor-clock: only for image topics"), std::string::npos)
      << not_images.err;
  auto no_packets = run_evfuse({"mcap", "export", file, "--topic", prefix + "/rgb/image", "--out",
                                (dir.path / "x").string(), "--sensor-clock", prefix + "/health"});
  EXPECT_EQ(no_packets.code, 2);
  EXPECT_NE(no_packets.err.find("has no event-packet channel '" + prefix + "/health'"),
            std::string::npos)
      << no_packets.err;
  auto events = run_evfuse({"mcap", "export", file, "--topic", prefix + "/events/packets", "--out",
                            (dir.path / "ev").string(), "--json"});
  ASSERT_EQ(events.code, 0) << events.err;
  EXPECT_EQ(nlohmann::json::parse(events.out)["events"], 1000);
  auto inspect = run_evfuse({"inspect", (dir.path / "ev" / "events.raw").string(), "--json"});
  ASSERT_EQ(inspect.code, 0) << inspect.err;
  const auto ij = nlohmann::json::parse(inspect.out);
  EXPECT_EQ(ij["events"], 1000);
  EXPECT_EQ(ij["on"], 500);
  EXPECT_EQ(ij["width"], 640);
  EXPECT_EQ(ij["errors"], 0);
  auto objects = run_evfuse({"mcap", "export", file, "--topic", prefix + "/fusion/objects", "--out",
                             (dir.path / "obj").string(), "--json"});
  ASSERT_EQ(objects.code, 0) << objects.err;
  const auto labels = nlohmann::json::parse(read_text(dir.path / "obj" / "objects.json"));
  EXPECT_EQ(labels["openlabel"]["frames"].size(), 10u);
  auto health = run_evfuse(
      {"mcap", "export", file, "--topic", prefix + "/health", "--out", (dir.path / "h").string()});
  ASSERT_EQ(health.code, 0) << health.err;
  EXPECT_NE(read_text(dir.path / "h" / "messages.jsonl").find("\"detail\":\"i=9\""),
            std::string::npos);
  auto bad =
      run_evfuse({"mcap", "export", file, "--topic", "nope", "--out", (dir.path / "x").string()});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("no channel 'nope'"), std::string::npos) << bad.err;
}

TEST(RecordReplay, ListenPrintsFusedObjectsWithLatency) {
  TempDir dir;
  const std::string prefix = unique("listen");
  auto listen = start({kEvfuse, "listen", "--topics", prefix + "/fusion/objects:FusedObjectList",
                       "--json", "--count", "15", "--duration", "60", "--openlabel",
                       (dir.path / "o.json").string(), "--profiles", kProfiles, "-q"});
  std::this_thread::sleep_for(milliseconds(500));
  auto pub = publisher(prefix, dir.path / "expect.json", 15, 2);
  ASSERT_EQ(pub.wait(milliseconds(60000)), 0) << pub.err();
  ASSERT_EQ(listen.wait(milliseconds(30000)), 0) << listen.err();
  std::istringstream lines(listen.out());
  int objects = 0;
  nlohmann::json summary;
  for (std::string line; std::getline(lines, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("summary")) {
      summary = j;
      continue;
    }
    EXPECT_EQ(j["objects"].size(), 2u);
    EXPECT_EQ(j["objects"][0]["track_id"], 2 * objects + 1);
    EXPECT_GE(j["latency_ms"].get<double>(), 0.0);
    ++objects;
  }
  EXPECT_EQ(objects, 15);
  const auto& t = summary["topics"][prefix + "/fusion/objects"];
  EXPECT_EQ(t["received"], 15);
  EXPECT_GT(t["latency_p99_ms"].get<double>(), 0.0);
  EXPECT_LT(t["latency_p50_ms"].get<double>(), 100.0);
  const auto labels = nlohmann::json::parse(read_text(dir.path / "o.json"));
  EXPECT_EQ(labels["openlabel"]["frames"].size(), 15u);
}

TEST(RecordReplay, BadInputsGetClearErrors) {
  TempDir dir;
  auto r = run_evfuse({"record", "--topics", "evfuse/unknown", "--out",
                       (dir.path / "x.mcap").string(), "--profiles", kProfiles});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("evfuse/unknown"), std::string::npos) << r.err;
  auto noext = run_evfuse({"record", "--out", (dir.path / "x.txt").string()});
  EXPECT_EQ(noext.code, 2);
  EXPECT_NE(noext.err.find(".mcap"), std::string::npos) << noext.err;
  const auto junk = dir.write("junk.mcap", "not an mcap file at all");
  auto info = run_evfuse({"mcap", "info", junk.string()});
  EXPECT_EQ(info.code, 2);
  EXPECT_NE(info.err.find(junk.string()), std::string::npos) << info.err;
  auto replay = run_evfuse({"replay", junk.string(), "--profiles", kProfiles});
  EXPECT_EQ(replay.code, 2);
  auto remap = run_evfuse({"replay", junk.string(), "--remap", "nonsense"});
  EXPECT_EQ(remap.code, 2);
  EXPECT_NE(remap.err.find("OLD=NEW"), std::string::npos) << remap.err;
  auto listen = run_evfuse(
      {"listen", "--topics", "evfuse/rgb/image", "--profiles", kProfiles, "--duration", "1"});
  EXPECT_EQ(listen.code, 2);
  EXPECT_NE(listen.err.find("stay on the roadside unit"), std::string::npos) << listen.err;
}

}  // namespace
}  // namespace evfuse::it
