#pragma once
/// @file
/// @brief Detection domain types: boxes in RGB pixels, scored detections and fused objects.

#include <cstdint>

namespace evfuse {

/// @brief An axis-aligned box in RGB pixels: top-left corner and size.
struct Box {
  float x = 0;
  float y = 0;
  float width = 0;
  float height = 0;

  friend bool operator==(const Box&, const Box&) = default;
};

/// @brief Which images saw an object (bit mask).
enum SourceMask : std::uint32_t {
  kSourceRgb = 1,      ///< the RGB image
  kSourceEvents = 2,   ///< the event frame
  kSourceBlended = 4,  ///< the early-fusion blended image
};

/// @brief One detector output.
struct Detection {
  Box box;
  float score = 0;  ///< 0..1
  std::uint32_t class_id = 0;

  friend bool operator==(const Detection&, const Detection&) = default;
};

/// @brief One tracked object after fusion.
struct FusedObject {
  std::uint64_t track_id = 0;
  std::uint32_t class_id = 0;
  float score = 0;
  Box box;
  float vx = 0;  ///< box-centre velocity, RGB pixels per second
  float vy = 0;
  std::uint32_t sources = 0;  ///< SourceMask bits that saw the object in this frame
  std::uint32_t age = 0;      ///< frames since the track started

  friend bool operator==(const FusedObject&, const FusedObject&) = default;
};

}  // namespace evfuse
