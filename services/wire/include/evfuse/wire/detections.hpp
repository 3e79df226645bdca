#pragma once
/// @file
/// @brief evfuse/detections/* and evfuse/fusion/objects samples <-> domain detections and fused
/// objects.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "evfuse/core/detection.hpp"
#include "evfuse/msg/DetectionsPubSubTypes.h"
#include "evfuse/msg/FusedObjectsPubSubTypes.h"
#include "evfuse/wire/header.hpp"

namespace evfuse::wire {

/// @brief One detector output list as published.
struct DetectionList {
  Meta meta;                 ///< stamp = capture time of the image the detector ran on
  std::uint32_t source = 0;  ///< SourceMask bit of the image
  std::vector<Detection> detections;
};

/// @brief One fused object list as published.
struct FusedObjectList {
  Meta meta;
  std::vector<FusedObject> objects;
};

/// @brief Fills a sample with up to kMaxDetections detections; returns how many were written.
std::size_t to_msg(const DetectionList& list, msg::DetectionList& out);
/// @brief Reads a sample; nullopt when its count exceeds kMaxDetections.
std::optional<DetectionList> from_msg(const msg::DetectionList& m);

/// @brief Fills a sample with up to kMaxObjects objects; returns how many were written.
std::size_t to_msg(const FusedObjectList& list, msg::FusedObjectList& out);
/// @brief Reads a sample; nullopt when its count exceeds kMaxObjects.
std::optional<FusedObjectList> from_msg(const msg::FusedObjectList& m);

}  // namespace evfuse::wire
