// evfuse replay: an MCAP recording back into DDS at its recorded timing (services/playback).
#include <cstdio>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "evfuse/service/stop.hpp"
#include "playback/replayer.hpp"

namespace evfuse::cli {

namespace {

struct ReplayCli {
  std::string file, profiles, participant = "evfuse_local";
  std::vector<std::string> topics, remap;
  double rate = 1, start_s = 0, duration_s = 0, wait_s = 0, spin_ms = 2;
  int domain = 0, rt_priority = 0;
  bool loop = false, json = false, quiet = false;
};

Nanoseconds from_seconds(double s) {
  return std::chrono::duration_cast<Nanoseconds>(std::chrono::duration<double>(s));
}

Result<playback::ReplayOptions> options_of(const ReplayCli& c) {
  playback::ReplayOptions o;
  o.file = c.file;
  o.profiles = c.profiles.empty() ? default_profiles() : std::filesystem::path(c.profiles);
  o.participant_profile = c.participant;
  o.domain = c.domain;
  o.rate = c.rate;
  o.loop = c.loop;
  o.topics = {c.topics.begin(), c.topics.end()};
  o.start = from_seconds(c.start_s);
  if (c.duration_s > 0) o.duration = from_seconds(c.duration_s);
  o.wait_for_subscribers = from_seconds(c.wait_s);
  o.spin = from_seconds(c.spin_ms / 1e3);
  o.realtime_priority = c.rt_priority;
  for (const std::string& r : c.remap) {
    const auto eq = r.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == r.size()) {
      return Error{"--remap '" + r + "': expected OLD=NEW"};
    }
    o.remap[r.substr(0, eq)] = r.substr(eq + 1);
  }
  return o;
}

nlohmann::ordered_json report_json(const playback::ReplayStats& s) {
  nlohmann::ordered_json topics = nlohmann::ordered_json::object();
  for (const auto& [name, t] : s.topics) {
    topics[name] = {
        {"topic", t.topic}, {"type", t.type}, {"published", t.published}, {"failed", t.failed}};
  }
  return {{"published", s.published},
          {"failed", s.failed},
          {"skipped_channels", s.skipped_channels},
          {"corrupt_chunks", s.corrupt_chunks},
          {"loops", s.loops},
          {"recorded_s", s.recorded_s},
          {"wall_s", s.wall_s},
          {"max_lateness_ms", s.max_lateness_ms},
          {"lateness_p50_ms", s.lateness_p50_ms},
          {"lateness_p95_ms", s.lateness_p95_ms},
          {"realtime", s.realtime},
          {"stopped", s.stopped},
          {"topics", topics}};
}

int run_replay(const ReplayCli& c) {
  auto o = options_of(c);
  if (!o) {
    std::cerr << "evfuse replay: " << o.error().message << std::endl;
    return 2;
  }
  service::StopSignal stop;
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  auto progress = [&](double done, double total, std::uint64_t n) {
    const auto now = std::chrono::steady_clock::now();
    if (c.quiet || (now - last < std::chrono::seconds(1) && done < total)) return;
    last = now;
    const double wall = std::chrono::duration<double>(now - t0).count();
    std::fprintf(stderr, "replay: %.1f / %.1f s (%.0f %%), rate %.2fx, %llu messages\n", done,
                 total, total > 0 ? 100.0 * done / total : 100.0, wall > 0 ? done / wall : 0.0,
                 static_cast<unsigned long long>(n));
  };
  auto r = playback::replay(
      o.value(), [&stop] { return stop.requested(); }, progress);
  if (!r) {
    std::cerr << "evfuse replay: " << r.error().message << std::endl;
    return 2;
  }
  if (!r->realtime_error.empty()) {
    std::cerr << "evfuse replay: warning: " << r->realtime_error << "; normal scheduling"
              << std::endl;
  }
  if (c.json) std::cout << report_json(r.value()).dump(2) << std::endl;
  if (!c.quiet) {
    std::fprintf(stderr, "replay: %llu messages published, %llu failed, in %.1f s\n",
                 static_cast<unsigned long long>(r->published),
                 static_cast<unsigned long long>(r->failed), r->wall_s);
  }
  return 0;
}

}  // namespace

void add_replay(CLI::App& app, int& exit_code) {
  auto c = std::make_shared<ReplayCli>();
  CLI::App* cmd = app.add_subcommand(
      "replay", "Publish an MCAP recording of evfuse topics into DDS with its recorded timing");
  cmd->add_option("file", c->file, "MCAP file (from evfuse record or the recorder service)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--rate", c->rate, "speed factor (0: as fast as possible)")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_flag("--loop", c->loop, "start over at the end, until SIGINT/SIGTERM");
  cmd->add_option("--topics", c->topics,
                  "recorded topics to replay, comma-separated (default: all)")
      ->delimiter(',');
  cmd->add_option("--start", c->start_s, "skip this many seconds of the recording")
      ->check(CLI::Range(0.0, 1e9));
  cmd->add_option("--duration", c->duration_s, "replay this many recorded seconds (0: all)")
      ->check(CLI::Range(0.0, 1e9));
  cmd->add_option("--remap", c->remap, "OLD=NEW: publish recorded topic OLD as NEW (repeatable)");
  cmd->add_option("--wait-for-subscribers", c->wait_s,
                  "wait up to this many seconds for a reader on every topic before starting")
      ->check(CLI::Range(0.0, 3600.0));
  cmd->add_option("--spin-ms", c->spin_ms,
                  "wait the last N ms before each due time by spinning, not sleeping: "
                  "sub-ms timing for a core's time; 0 sleeps only")
      ->check(CLI::Range(0.0, 50.0))
      ->capture_default_str();
  cmd->add_option("--rt-priority", c->rt_priority,
                  "send on schedule from a SCHED_FIFO thread of this priority (1..99; needs "
                  "CAP_SYS_NICE or LimitRTPRIO; refused: a warning, normal scheduling)")
      ->check(CLI::Range(0, 99));
  cmd->add_option("--profiles", c->profiles, "Fast DDS XML profiles (default: deploy/dds)");
  cmd->add_option("--participant-profile", c->participant, "participant profile (evfuse_local)");
  cmd->add_option("--domain", c->domain, "DDS domain")->check(CLI::Range(0, 232));
  cmd->add_flag("--json", c->json, "print a JSON report at the end");
  cmd->add_flag("-q,--quiet", c->quiet, "no progress lines");
  cmd->callback([c, &exit_code] { exit_code = run_replay(*c); });
}

}  // namespace evfuse::cli
