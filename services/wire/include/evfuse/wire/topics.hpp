#pragma once
/// @file
/// @brief The IDL topic types a service names when it creates a dds::Publisher or
/// dds::Subscriber. Services name the types only through these aliases and read or fill samples
/// only through the to_msg / from_msg functions of evfuse/wire.

#include "evfuse/msg/DetectionsPubSubTypes.h"
#include "evfuse/msg/EventPacketPubSubTypes.h"
#include "evfuse/msg/ExtrinsicPubSubTypes.h"
#include "evfuse/msg/FusedObjectsPubSubTypes.h"
#include "evfuse/msg/HealthPubSubTypes.h"
#include "evfuse/msg/ImagePubSubTypes.h"
#include "evfuse/msg/TriggersPubSubTypes.h"

namespace evfuse::wire {

using EventPacketTopic = msg::EventPacketPubSubType;         ///< evfuse/events/packets
using TriggerPacketTopic = msg::TriggerPacketPubSubType;     ///< evfuse/events/triggers
using ImageTopic = msg::ImagePubSubType;                     ///< images, frames, masks
using ExtrinsicTopic = msg::ExtrinsicCalibrationPubSubType;  ///< evfuse/calibration/extrinsic
using DetectionsTopic = msg::DetectionListPubSubType;        ///< evfuse/detections/*
using FusedObjectsTopic = msg::FusedObjectListPubSubType;    ///< evfuse/fusion/objects
using HealthTopic = msg::ServiceHealthPubSubType;            ///< evfuse/health

/// @brief The sample types of the topics, for code that holds samples outside a DDS loan.
using ImageMsg = ImageTopic::type;
using EventPacketMsg = EventPacketTopic::type;
using TriggerPacketMsg = TriggerPacketTopic::type;
using DetectionsMsg = DetectionsTopic::type;
using FusedObjectsMsg = FusedObjectsTopic::type;
using ExtrinsicMsg = ExtrinsicTopic::type;
using HealthMsg = HealthTopic::type;

/// @brief Most events in one evfuse/events/packets sample.
inline constexpr std::size_t kEventPacketCapacity = EVFUSE_EVENT_PACKET_CAPACITY;
/// @brief Most trigger edges in one evfuse/events/triggers sample.
inline constexpr std::size_t kTriggerPacketCapacity = EVFUSE_TRIGGER_PACKET_CAPACITY;
/// @brief Most pixel bytes in one image sample (1920 x 1200 x 3).
inline constexpr std::size_t kImageMaxBytes = EVFUSE_IMAGE_MAX_BYTES;
/// @brief Most detections in one evfuse/detections/* sample.
inline constexpr std::size_t kMaxDetections = EVFUSE_MAX_DETECTIONS;
/// @brief Most objects in one evfuse/fusion/objects sample.
inline constexpr std::size_t kMaxObjects = EVFUSE_MAX_OBJECTS;

}  // namespace evfuse::wire
