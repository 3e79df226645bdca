#pragma once
/// @file
/// @brief detector: subscribes to one image stream (evfuse/rgb/image, evfuse/events/frame or
/// evfuse/fusion/blended), runs a detect::Backend on the newest image (DetectorCore) and
/// publishes the detections on evfuse/detections/<instance> with the image's stamp and sequence.

#include "evfuse/service/args.hpp"
#include "evfuse/service/stop.hpp"

namespace evfuse::detector {

/// @brief Runs the service until stopped.
int run(const service::ServiceArgs& args, service::StopSignal& stop);

}  // namespace evfuse::detector
