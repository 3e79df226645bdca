#pragma once
/// @file
/// @brief Extends a camera's wrapping frame (block) id to a 64-bit sequence and classifies each
/// step: next frame, frames lost, id wrap, or a camera restart.

#include <cstdint>

namespace evfuse {

/// @brief What one frame id says about the stream.
struct FrameIdStep {
  std::uint64_t sequence = 0;  ///< Monotonic frame count since the first frame (restarts go on).
  std::uint64_t lost = 0;      ///< Frames skipped between the previous id and this one.
  bool wrapped = false;        ///< The id passed its maximum and started again.
  bool restarted = false;      ///< Not explainable by loss (duplicate, backwards or huge jump):
                               ///< the camera restarted its counter; `lost` is 0.
};

/// @brief GigE Vision 1.x block ids are 16 bits and skip 0 (65535 -> 1); GEV 2 extended ids are
/// 64 bits. A forward step of more than `max_gap` ids is taken for a restart, not for loss.
class FrameIdUnwrapper {
 public:
  /// @brief Configuration.
  struct Params {
    int bits = 16;                 ///< Width of the id counter, 1..64.
    bool zero_is_invalid = true;   ///< The counter skips 0 when it wraps (GigE Vision).
    std::uint64_t max_gap = 1000;  ///< Larger forward steps are restarts.
  };

  explicit FrameIdUnwrapper(const Params& params) : p_(params) {}

  /// @brief Classifies the next received id.
  FrameIdStep next(std::uint64_t id);
  /// @brief Forgets the previous id (the next one starts a new run, sequence continues).
  void reset() { have_ = false; }
  /// @brief Totals since construction.
  std::uint64_t wraps() const noexcept { return wraps_; }
  std::uint64_t restarts() const noexcept { return restarts_; }
  std::uint64_t lost() const noexcept { return lost_; }

 private:
  std::uint64_t forward_distance(std::uint64_t from, std::uint64_t to) const;

  Params p_;
  bool have_ = false;
  bool started_ = false;
  std::uint64_t last_id_ = 0;
  std::uint64_t sequence_ = 0;
  std::uint64_t wraps_ = 0, restarts_ = 0, lost_ = 0;
};

}  // namespace evfuse
