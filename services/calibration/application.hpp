#pragma once
/// @file
/// @brief calibration: subscribes to evfuse/rgb/image and evfuse/events/packets, calibrates the
/// event -> RGB transform on a worker thread (once, periodically or on SIGUSR1), publishes
/// accepted results on evfuse/calibration/extrinsic (transient-local) and monitors drift.

#include "evfuse/service/args.hpp"
#include "evfuse/service/stop.hpp"

namespace evfuse::calibration {

/// @brief Runs the service until stopped.
int run(const service::ServiceArgs& args, service::StopSignal& stop);

}  // namespace evfuse::calibration
