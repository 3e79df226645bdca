// evfuse listen: the traffic-control-center consumer (services/playback/listener).
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "evfuse/service/stop.hpp"
#include "playback/listener.hpp"

namespace evfuse::cli {

namespace {

struct ListenCli {
  std::vector<std::string> topics;
  std::string profiles, participant = "evfuse_udp_loopback", openlabel, classes;
  double duration_s = 0;
  std::uint64_t count = 0;
  int domain = 0;
  bool json = false, quiet = false;
};

int run_listen(const ListenCli& c) {
  playback::ListenOptions o;
  o.profiles = c.profiles.empty() ? default_profiles() : std::filesystem::path(c.profiles);
  o.participant_profile = c.participant;
  o.domain = c.domain;
  o.topics = c.topics;
  o.json_lines = c.json;
  o.openlabel = c.openlabel;
  o.class_map = c.classes;
  o.duration = std::chrono::duration_cast<Nanoseconds>(std::chrono::duration<double>(c.duration_s));
  o.count = c.count;
  service::StopSignal stop;
  auto r = playback::listen(
      o, [&stop] { return stop.requested(); }, std::cout, c.quiet ? nullptr : &std::cerr);
  if (!r) {
    std::cerr << "evfuse listen: " << r.error().message << std::endl;
    return 2;
  }
  nlohmann::ordered_json summary = {{"summary", true},
                                    {"seconds", r->seconds},
                                    {"received", r->received},
                                    {"openlabel_frames", r->openlabel_frames}};
  for (const auto& t : r->topics) {
    summary["topics"][t.topic] = {{"type", t.type},
                                  {"received", t.received},
                                  {"rate_hz", t.rate_hz},
                                  {"latency_p50_ms", t.latency_p50_ms},
                                  {"latency_p99_ms", t.latency_p99_ms},
                                  {"latency_max_ms", t.latency_max_ms}};
  }
  (c.json ? std::cout : std::cerr) << summary.dump() << std::endl;
  return 0;
}

}  // namespace

void add_listen(CLI::App& app, int& exit_code) {
  auto c = std::make_shared<ListenCli>();
  CLI::App* cmd = app.add_subcommand(
      "listen",
      "Traffic-control-center consumer: fused objects (and health) over UDP as JSON lines or "
      "OpenLABEL, with rates and capture-to-arrival latency");
  cmd->add_option("--topics", c->topics,
                  "TOPIC or TOPIC:TYPE, comma-separated (default: evfuse/fusion/objects,"
                  "evfuse/health)")
      ->delimiter(',');
  cmd->add_flag("--json", c->json, "print every sample as a JSON line on stdout");
  cmd->add_option("--openlabel", c->openlabel, "write the fused objects as OpenLABEL 1.0.0");
  cmd->add_option("--classes", c->classes, "class-map YAML (default: the TUMTraf classes)");
  cmd->add_option("--duration", c->duration_s, "stop after this many seconds (0: until signalled)")
      ->check(CLI::Range(0.0, 1e9));
  cmd->add_option("--count", c->count, "stop after this many samples (0: no limit)");
  cmd->add_option("--profiles", c->profiles, "Fast DDS XML profiles (default: deploy/dds)");
  cmd->add_option("--participant-profile", c->participant,
                  "participant profile: evfuse_udp_loopback (default), evfuse_discovery_client "
                  "(through a discovery server), ...");
  cmd->add_option("--domain", c->domain, "DDS domain")->check(CLI::Range(0, 232));
  cmd->add_flag("-q,--quiet", c->quiet, "no status lines on stderr");
  cmd->callback([c, &exit_code] { exit_code = run_listen(*c); });
}

}  // namespace evfuse::cli
