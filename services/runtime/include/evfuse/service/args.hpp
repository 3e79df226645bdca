#pragma once
/// @file
/// @brief Command line shared by every service: --config, --check-config, --log-level,
/// --run-for, --help, --version.

#include <filesystem>
#include <optional>
#include <string>

namespace evfuse::service {

/// @brief What a service was asked to do.
struct ServiceArgs {
  std::filesystem::path config;  ///< the service's YAML file
  std::string log_level;         ///< overrides service.log_level when non-empty
  double run_for_s = 0;          ///< > 0: stop by itself after this many seconds (demos, tests)
  bool check_config = false;     ///< validate the YAML and exit
};

/// @brief Static description of a service for --help and --version.
struct ServiceInfo {
  std::string name;
  std::string description;
};

/// @brief Parses argv. Returns nullopt when the process should exit now (help, version, error),
/// with the exit code in `exit_code`.
std::optional<ServiceArgs> parse_args(int argc, char** argv, const ServiceInfo& info,
                                      int& exit_code);

class StopSignal;

/// @brief A service's whole main(): parses argv, installs the stop signal, calls `run`.
int service_main(int argc, char** argv, const ServiceInfo& info,
                 int (*run)(const ServiceArgs&, StopSignal&));

}  // namespace evfuse::service
