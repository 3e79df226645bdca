#pragma once
/// @file
/// @brief What every service process has besides its algorithm: logging, a DDS participant from
/// the XML profiles, periodic evfuse/health samples, and systemd READY/WATCHDOG/STOPPING.
///
/// A service's run function:
/// @code
///   return service::run<Params>(args, stop, info, [](const Params& p, service::Runtime& rt) {
///     ... create publishers/subscribers on rt.participant() ...
///     rt.ready();
///     while (!rt.stop_requested()) { rt.heartbeat(); ... }
///     return 0;
///   });
/// @endcode

#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include <spdlog/spdlog.h>

#include "evfuse/config/common_params.hpp"
#include "evfuse/config/document.hpp"
#include "evfuse/dds/participant.hpp"
#include "evfuse/dds/waitset.hpp"
#include "evfuse/service/args.hpp"
#include "evfuse/service/exit_code.hpp"
#include "evfuse/service/health.hpp"
#include "evfuse/service/instance_lock.hpp"
#include "evfuse/service/stop.hpp"

namespace evfuse::service {

/// @brief The per-process runtime shared by all services.
class Runtime {
 public:
  /// @brief Takes the instance lock (one process per service.name and domain), sets up logging
  /// and the participant; cleans stale data-sharing segments first.
  static Result<std::unique_ptr<Runtime>> create(const config::ServiceSection& service,
                                                 const config::DdsSection& dds,
                                                 const ServiceArgs& args, StopSignal& stop);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  const std::shared_ptr<dds::Participant>& participant() const { return participant_; }
  /// @brief dds.realtime_priority when it was granted, else 0: a service creating readers whose
  /// listener threads should run real-time creates them inside a ScopedRealtime of it.
  int realtime_priority() const { return realtime_priority_; }
  HealthCounters& health() { return health_; }
  spdlog::logger& log() { return *logger_; }

  /// @brief Tells systemd (and evfuse/health) that the service is up.
  void ready();
  /// @brief Call from the main loop at least every watchdog period: proves the loop is alive.
  void heartbeat();
  /// @brief True on SIGINT/SIGTERM or when --run-for elapsed.
  bool stop_requested() const;
  /// @brief Sleeps up to `d`, waking early on a stop request.
  bool wait_for_stop(Nanoseconds d);
  /// @brief Waits on the inputs attached to `ws` up to `timeout` (never past --run-for's end).
  /// Call watch() once first so that a stop or user request (SIGUSR1) wakes the wait at once.
  dds::Ready wait(dds::WaitSet& ws, Nanoseconds timeout);
  /// @brief Wakes `ws` on every stop or user request while the returned listener lives.
  StopSignal::Listener watch(dds::WaitSet& ws);

 private:
  Runtime(StopSignal& stop, config::ServiceSection service, const ServiceArgs& args);
  void housekeeping();
  /// @brief Publishes one sample; state starting/running/degraded unless `fixed_state` is set.
  void publish_health(const char* fixed_state);

  StopSignal& stop_;
  config::ServiceSection service_;
  Timestamp deadline_{};
  std::shared_ptr<spdlog::logger> logger_;
  std::optional<InstanceLock> instance_;  // outlives the participant
  std::shared_ptr<dds::Participant> participant_;
  int realtime_priority_ = 0;
  struct HealthWriter;
  std::unique_ptr<HealthWriter> health_writer_;
  HealthCounters health_;
  std::atomic<std::int64_t> last_heartbeat_ns_{0};
  std::atomic<bool> ready_{false};
  std::atomic<bool> closing_{false};
  std::thread housekeeping_;
};

/// @brief The data_writer/data_reader profiles of every topic family the services use
/// (deploy/dds/evfuse_profiles.xml defines them all).
dds::ProfileNeeds endpoint_profiles();

/// @brief What a start needs that loading the YAML does not show: the DDS profiles file parses and
/// defines the participant profile and the endpoint profiles of every evfuse topic family, and
/// the checks of `P::preflight()` when P has one (a source file readable and of a known format...).
/// Issues carry the YAML key they come from.
template <class P>
config::Issues preflight(const P& params) {
  config::Issues issues;
  const auto& dds = params.dds;
  if (Status s = dds::load_profiles(dds.profiles_file); !s) {
    issues.push_back({"dds.profiles_file", s.error().message});
  } else if (Status p = dds::check_participant_profile(dds.profiles_file, dds.participant_profile);
             !p) {
    issues.push_back({"dds.participant_profile", p.error().message});
  } else if (Status e = dds::check_endpoint_profiles(dds.profiles_file, endpoint_profiles()); !e) {
    issues.push_back({"dds.profiles_file", e.error().message});
  }
  if constexpr (requires { params.preflight(); }) {
    for (auto& i : params.preflight()) issues.push_back(std::move(i));
  }
  return issues;
}

/// @brief Loads and validates `P` from args.config, runs preflight() (exit 2 with one
/// "file:line: key 'k': message" line on error; --check-config stops here with "OK"), builds the
/// Runtime (exit 3 on failure) and runs `body`.
template <class P>
int run(const ServiceArgs& args, StopSignal& stop,
        const std::function<int(const P&, Runtime&)>& body) {
  const auto doc = config::Document::open(args.config);
  auto params = config::load<P>(doc);
  if (!params) {
    std::cerr << params.error().message << std::endl;
    return kExitConfig;
  }
  if (const auto issues = preflight(params.value()); !issues.empty()) {
    std::cerr << doc.value().format(issues.front()) << std::endl;
    return kExitConfig;
  }
  if (args.check_config) {
    std::cout << args.config.string() << ": OK" << std::endl;
    return kExitOk;
  }
  auto rt = Runtime::create(params->service, params->dds, args, stop);
  if (!rt) {
    std::cerr << args.config.string() << ": " << rt.error().message << std::endl;
    return kExitStartup;
  }
  const int code = body(params.value(), *rt.value());
  rt.value()->log().info("stopped (exit {})", code);
  return code;
}

}  // namespace evfuse::service
