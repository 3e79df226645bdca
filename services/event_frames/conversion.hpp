#pragma once
/// @file
/// @brief evfuse/events/packets samples -> domain events; event frames -> evfuse/events/frame.

#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/core/event.hpp"
#include "evfuse/msg/EventPacketPubSubTypes.h"
#include "evfuse/msg/ImagePubSubTypes.h"

namespace evfuse::event_frames {

/// @brief Appends a packet's events; returns false (appending nothing) when it is malformed.
bool from_msg(const msg::EventPacket& packet, std::vector<Event>& out);

/// @brief Fills a (loaned) Image with an 8-bit single-channel frame (time surfaces are scaled:
/// [0, 1] -> [0, 255], signed [-1, 1] -> [0, 255]) and its checksum.
void to_msg(const cv::Mat& frame, Microseconds sensor_t, Timestamp stamp, std::uint64_t seq,
            std::uint32_t sensor_id, bool signed_surface, msg::Image& out);

}  // namespace evfuse::event_frames
