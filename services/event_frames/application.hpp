#pragma once
/// @file
/// @brief event_frames: subscribes to evfuse/events/packets (and optionally RGB frame stamps and
/// the extrinsic calibration), filters, accumulates frames, aligns them into the RGB geometry and
/// publishes evfuse/events/frame.

#include "evfuse/service/args.hpp"
#include "evfuse/service/stop.hpp"

namespace evfuse::event_frames {

/// @brief Runs the service until stopped.
int run(const service::ServiceArgs& args, service::StopSignal& stop);

}  // namespace evfuse::event_frames
