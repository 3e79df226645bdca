// evfuse record: the recorder service's code (services/recorder) run in this process, with the
// topics and the output file from the command line and the rest from the recorder's YAML.
#include <filesystem>
#include <iostream>
#include <memory>

#include <unistd.h>

#include "commands.hpp"
#include "evfuse/config/document.hpp"
#include "evfuse/service/runtime.hpp"
#include "recorder/application.hpp"

namespace evfuse::cli {

namespace {

namespace fs = std::filesystem;

struct RecordOptions {
  std::vector<std::string> topics;
  std::string out, config, profiles, compression, report;
  double duration_s = 0;
  int domain = -1, rt_priority = -1;
  double progress_s = 1;
};

fs::path default_recorder_config() {
  const fs::path installed = fs::path(EVFUSE_INSTALLED_CONFIG_DIR) / "recorder.yaml";
  if (fs::exists(installed)) return installed;
  return fs::path(EVFUSE_SOURCE_CONFIG_DIR) / "recorder.yaml";
}

/// @brief The YAML's parameters with the command line's overrides, validated.
Result<recorder::Params> load_params(const RecordOptions& o, const fs::path& config) {
  auto doc = config::Document::open(config);
  if (!doc) return doc.error();
  recorder::Params p;
  try {
    p = recorder::Params::from_yaml(doc->root());
    doc->check_unknown_keys();
  } catch (const config::ConfigError& e) {
    return Error{e.what()};
  }
  p.service.name = "record_" + std::to_string(getpid());  // beside others and the service
  if (!o.topics.empty()) p.topics = o.topics;
  p.output.path = fs::absolute(o.out);
  p.output.timestamped = false;
  if (!o.profiles.empty()) p.dds.profiles_file = fs::absolute(o.profiles);
  if (o.domain >= 0) p.dds.domain_id = o.domain;
  if (o.rt_priority >= 0) p.dds.realtime_priority = o.rt_priority;
  if (!o.compression.empty()) {
    p.compression = o.compression;
    if (auto c = io::mcap::parse_compression(o.compression)) p.output.writer.compression = *c;
  }
  p.report_path = o.report.empty() ? fs::path() : fs::absolute(o.report);
  config::Issues issues = p.validate();
  for (auto& i : service::preflight(p)) issues.push_back(std::move(i));
  if (!issues.empty()) {
    const config::Issue& i = issues.front();
    const bool from_cli = i.key == "output.path" || i.key == "input.topics" ||
                          i.key == "output.compression" || i.key == "output.report_path";
    return Error{(from_cli ? std::string("evfuse record") : config.string()) + ": " + i.key + ": " +
                 i.message};
  }
  return p;
}

int run_record(const RecordOptions& o) {
  const fs::path config = o.config.empty() ? default_recorder_config() : fs::path(o.config);
  auto p = load_params(o, config);
  if (!p) {
    std::cerr << p.error().message << std::endl;
    return 2;
  }
  service::StopSignal stop;
  service::ServiceArgs args{.config = config, .log_level = "", .run_for_s = o.duration_s};
  auto rt = service::Runtime::create(p->service, p->dds, args, stop);
  if (!rt) {
    std::cerr << "evfuse record: " << rt.error().message << std::endl;
    return 3;
  }
  return recorder::record(p.value(), *rt.value(), o.progress_s);
}

}  // namespace

void add_record(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RecordOptions>();
  CLI::App* cmd = app.add_subcommand(
      "record",
      "Record evfuse topics to an MCAP file until SIGINT/SIGTERM or --duration (the recorder "
      "service's code; settings from its YAML)");
  cmd->add_option("--topics", o->topics,
                  "TOPIC or TOPIC:TYPE, comma-separated (default: every evfuse topic)")
      ->delimiter(',');
  cmd->add_option("-o,--out", o->out, "MCAP file to write (split files get _000, _001, ...)")
      ->required();
  cmd->add_option("--duration", o->duration_s, "stop after this many seconds (0: until signalled)")
      ->check(CLI::Range(0.0, 1e9));
  cmd->add_option("-c,--config", o->config,
                  "recorder YAML (default: the installed or source deploy/config/recorder.yaml)");
  cmd->add_option("--profiles", o->profiles, "Fast DDS XML profiles (default: the YAML's)");
  cmd->add_option("--rt-priority", o->rt_priority,
                  "SCHED_FIFO priority of the DDS threads that receive and stamp samples "
                  "(1..99, 0: normal; default: the YAML's dds.realtime_priority)")
      ->check(CLI::Range(0, 99));
  cmd->add_option("--domain", o->domain, "DDS domain (default: the YAML's)")
      ->check(CLI::Range(0, 232));
  cmd->add_option("--compression", o->compression, "zstd | none (default: the YAML's)");
  cmd->add_option("--report", o->report, "write a JSON run report (per-topic counts, MB/s)");
  cmd->add_option("--progress", o->progress_s, "seconds between progress lines (0: none)")
      ->check(CLI::Range(0.0, 3600.0));
  cmd->callback([o, &exit_code] { exit_code = run_record(*o); });
}

}  // namespace evfuse::cli
