#pragma once
/// @file
/// @brief evfuse/events/packets and evfuse/rgb/image samples -> domain data; a calibration
/// result -> evfuse/calibration/extrinsic.

#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/calib/pipeline.hpp"
#include "evfuse/core/event.hpp"
#include "evfuse/msg/EventPacketPubSubTypes.h"
#include "evfuse/msg/ExtrinsicPubSubTypes.h"
#include "evfuse/msg/ImagePubSubTypes.h"

namespace evfuse::calibration {

/// @brief Appends a packet's events; returns false (appending nothing) when it is malformed.
bool from_msg(const msg::EventPacket& packet, std::vector<Event>& out);

/// @brief Copies a BGR8 (CV_8UC3) or MONO8 (CV_8UC1) image; false for another encoding or
/// inconsistent sizes.
bool from_msg(const msg::Image& image, cv::Mat& out);

/// @brief Fills an ExtrinsicCalibration from an accepted result: status REFINED when the
/// photometric stage was accepted, else COARSE; `inliers` = the final ICP point pairs.
void to_msg(const calib::CalibrationResult& r, cv::Size event_size, cv::Size rgb_size,
            const msg::SampleHeader& header, msg::ExtrinsicCalibration& out);

}  // namespace evfuse::calibration
