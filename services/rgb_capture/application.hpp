#pragma once
/// @file
/// @brief rgb_capture: captures a GigE Vision camera through Aravis (or replays a video / image
/// folder), converts frames to BGR8, optionally undistorts them, and publishes evfuse/rgb/image.

#include "evfuse/service/args.hpp"
#include "evfuse/service/stop.hpp"

namespace evfuse::rgb_capture {

/// @brief Runs the service until stopped (or, for files without loop, until the last frame).
int run(const service::ServiceArgs& args, service::StopSignal& stop);

}  // namespace evfuse::rgb_capture
