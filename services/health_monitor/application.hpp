#pragma once
/// @file
/// @brief health_monitor: subscribes to evfuse/health, logs a status table, flags services that
/// went silent, and optionally appends every sample to a JSON-lines file.

#include "evfuse/service/args.hpp"
#include "evfuse/service/stop.hpp"

namespace evfuse::health_monitor {

/// @brief Runs the service until stopped; returns the exit code.
int run(const service::ServiceArgs& args, service::StopSignal& stop);

}  // namespace evfuse::health_monitor
