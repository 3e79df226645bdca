#pragma once
/// @file
/// @brief event_driver: replays an event recording (any supported format) at real time, a speed
/// factor or as fast as possible, optionally removes flicker, and publishes
/// evfuse/events/packets (zero-copy) and evfuse/events/triggers.

#include "evfuse/service/args.hpp"
#include "evfuse/service/stop.hpp"

namespace evfuse::event_driver {

/// @brief Runs the service until the recording ends (unless looping) or a stop is requested.
int run(const service::ServiceArgs& args, service::StopSignal& stop);

}  // namespace evfuse::event_driver
