#include "evfuse/service/args.hpp"

#include <CLI/CLI.hpp>

#include "evfuse/service/exit_code.hpp"
#include "evfuse/service/stop.hpp"

namespace evfuse::service {

std::optional<ServiceArgs> parse_args(int argc, char** argv, const ServiceInfo& info,
                                      int& exit_code) {
  CLI::App app{info.description, info.name};
  app.set_version_flag("--version", std::string("evfuse ") + EVFUSE_VERSION);
  ServiceArgs args;
  std::string config;
  app.add_option("-c,--config", config,
                 "YAML configuration (see deploy/config/" + info.name + ".yaml)")
      ->required();
  app.add_flag("--check-config", args.check_config, "validate the configuration and exit");
  app.add_option("--log-level", args.log_level, "override service.log_level")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  app.add_option("--run-for", args.run_for_s,
                 "stop after this many seconds, at most 1e9 (0: until signalled)")
      ->check(CLI::Number)
      ->check(CLI::Range(0.0, 1e9));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    exit_code = app.exit(e) == 0 ? kExitOk : kExitUsage;  // --help and --version exit 0
    return std::nullopt;
  }
  args.config = config;
  return args;
}

int service_main(int argc, char** argv, const ServiceInfo& info,
                 int (*run)(const ServiceArgs&, StopSignal&)) {
  int exit_code = 0;
  const auto args = parse_args(argc, argv, info, exit_code);
  if (!args) return exit_code;
  StopSignal stop;
  return run(*args, stop);
}

}  // namespace evfuse::service
