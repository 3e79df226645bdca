#pragma once
/// @file
/// @brief motion: subscribes to evfuse/rgb/image, runs vision::MotionPipeline (stabilise ->
/// two/three-frame difference -> KNN -> track gate) and publishes the mask on evfuse/rgb/motion
/// with the source image's stamp.

#include "evfuse/service/args.hpp"
#include "evfuse/service/stop.hpp"

namespace evfuse::motion {

/// @brief Runs the service until stopped.
int run(const service::ServiceArgs& args, service::StopSignal& stop);

}  // namespace evfuse::motion
