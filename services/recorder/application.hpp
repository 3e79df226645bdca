#pragma once
/// @file
/// @brief recorder: subscribes to evfuse topics and writes every sample to MCAP (RecorderCore).
/// Also run in-process by `evfuse record`.

#include "evfuse/service/args.hpp"
#include "evfuse/service/runtime.hpp"
#include "evfuse/service/stop.hpp"
#include "recorder/params.hpp"

namespace evfuse::recorder {

/// @brief Records until stopped (SIGINT/SIGTERM, --run-for), then closes the file; prints a
/// progress line every `progress_s` seconds to stderr when > 0 (the command line).
int record(const Params& p, service::Runtime& rt, double progress_s = 0);

/// @brief Runs the service until stopped.
int run(const service::ServiceArgs& args, service::StopSignal& stop);

}  // namespace evfuse::recorder
