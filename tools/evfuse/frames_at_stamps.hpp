#pragma once
/// @file
/// @brief The event_frames service's FrameBuilder over a whole event recording, offline, with a
/// frame requested at each RGB stamp (common clock = sensor time): `evfuse frames` and
/// `evfuse label`.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include "evfuse/core/result.hpp"
#include "evfuse/core/time.hpp"
#include "frame_builder.hpp"
#include "params.hpp"

namespace evfuse::cli {

/// @brief What the builder saw.
struct RenderCounts {
  std::uint64_t events = 0;  ///< Events decoded.
  std::uint64_t kept = 0;    ///< Events the filters kept.
  std::uint64_t errors = 0;  ///< Corrupt words the decoder skipped.
};

/// @brief Decodes `events` (any evfuse event format) packet by packet through a FrameBuilder of
/// `params` and hands every finished frame to `sink`; `stop()` is asked after each packet (a
/// sink that failed). Errors: the file cannot be read, its sensor is not params.sensor, it holds
/// no event.
Result<RenderCounts> render_at_stamps(const std::filesystem::path& events,
                                      const event_frames::Params& params,
                                      const std::vector<Microseconds>& stamps,
                                      const event_frames::FrameBuilder::Sink& sink,
                                      const std::function<bool()>& stop);

}  // namespace evfuse::cli
