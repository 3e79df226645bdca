// EVT 3.0 decoder. Word types (bits 15..12): evt3_format.hpp; reserved types are counted as
// errors.

#include "evfuse/io/evt3_decoder.hpp"

#include <bit>

#include "evt3_format.hpp"
#include "word_io.hpp"

namespace evfuse::io {
namespace {

using detail::evt3::kAddrX;
using detail::evt3::kAddrY;
using detail::evt3::kContinued12;
using detail::evt3::kContinued4;
using detail::evt3::kExtTrigger;
using detail::evt3::kOthers;
using detail::evt3::kTimeHigh;
using detail::evt3::kTimeLow;
using detail::evt3::kTypeShift;
using detail::evt3::kVect12;
using detail::evt3::kVect8;
using detail::evt3::kVectBaseX;

/// Most events one word can produce (VECT_12).
constexpr std::size_t kMaxEventsPerWord = 12;
/// Words decoded per staging block.
constexpr std::size_t kStageWords = 512;

}  // namespace

void Evt3Decoder::decode(std::span<const std::uint8_t> chunk, std::vector<Event>& events,
                         std::vector<TriggerEvent>& triggers) {
  detail::decode_chunk(
      carry_, chunk, stats_, events, triggers,
      [&](const std::uint8_t* p, std::size_t n) { decode_words(p, n, events, triggers); });
}

void Evt3Decoder::decode_words(const std::uint8_t* p, std::size_t n, std::vector<Event>& events,
                               std::vector<TriggerEvent>& triggers) {
  // Mid-stream start: nothing is meaningful before the first TIME_HIGH.
  std::size_t i = detail::sync_to_time_high<std::uint16_t>(p, n, kTimeHigh, synced_, stats_);
  if (i == n) return;
  // Events go to a fixed staging area first (raw stores, no capacity checks), then to `events`
  // in one bulk insert per block.
  if (stage_.size() < kStageWords * kMaxEventsPerWord) {
    stage_.resize(kStageWords * kMaxEventsPerWord);
  }
  const std::uint32_t max_x = detail::limit(geometry_.width, detail::kCoordLimit);
  const std::uint32_t max_y = detail::limit(geometry_.height, detail::kCoordLimit);
  std::int64_t t = time_;
  std::uint32_t y = y_;
  std::uint32_t base_x = base_x_;
  Polarity vp = vect_polarity_;
  std::uint64_t errors = 0;
  std::uint64_t oob = 0;
  while (i < n) {
    const std::size_t end = std::min(n, i + kStageWords);
    Event* out = stage_.data();
    for (; i < end; ++i) {
      const auto w = detail::load_le<std::uint16_t>(p + 2 * i);
      const std::uint32_t type = w >> kTypeShift;
      // Hot path, branch-free: EVT_ADDR_X (store, keep if valid) and EVT_ADDR_Y (new row).
      if (type == kAddrX || type == kAddrY) {
        const std::uint32_t v = w & 0x7FFu;
        const bool is_x = type == kAddrX;
        *out = Event{Microseconds{t}, static_cast<std::uint16_t>(v), static_cast<std::uint16_t>(y),
                     static_cast<Polarity>((w >> 11) & 1)};
        const bool keep = is_x & (v < max_x) & (y < max_y);
        out += keep ? 1 : 0;
        oob += (is_x & !keep) ? 1 : 0;
        y = is_x ? y : v;
        continue;
      }
      switch (type) {
        case kVectBaseX:
          base_x = w & 0x7FFu;
          vp = static_cast<Polarity>((w >> 11) & 1);
          break;
        case kVect12:
        case kVect8: {
          const bool is12 = type == kVect12;
          std::uint32_t mask = is12 ? (w & 0xFFFu) : (w & 0xFFu);
          const std::uint32_t span = is12 ? 12 : 8;
          const bool fast = y < max_y && base_x + span <= max_x;
          while (mask != 0) {
            const std::uint32_t x = base_x + static_cast<std::uint32_t>(std::countr_zero(mask));
            mask &= mask - 1;
            *out = Event{Microseconds{t}, static_cast<std::uint16_t>(x),
                         static_cast<std::uint16_t>(y), vp};
            const bool keep = fast || (x < max_x && y < max_y);
            out += keep ? 1 : 0;
            oob += keep ? 0 : 1;
          }
          base_x = (base_x + span) & 0xFFFFu;
          break;
        }
        case kTimeLow:
          time_low_ = static_cast<std::uint16_t>(w & 0xFFF);
          t = (time_high_ << 12) | time_low_;
          break;
        case kTimeHigh:
          time_high_ = detail::extend_time_high<12>(time_high_, w & 0xFFFu, stats_.time_wraps);
          t = (time_high_ << 12) | time_low_;
          break;
        case kExtTrigger:
          triggers.push_back(TriggerEvent{Microseconds{t},
                                          static_cast<std::uint8_t>((w >> 8) & 0xF),
                                          static_cast<std::uint8_t>(w & 1)});
          break;
        case kContinued4:
        case kContinued12:
        case kOthers:
          break;  // Vendor extensions: no CD payload for us.
        default:
          ++errors;
          break;
      }
    }
    events.insert(events.end(), stage_.data(), out);
  }
  time_ = t;
  y_ = static_cast<std::uint16_t>(y);
  base_x_ = static_cast<std::uint16_t>(base_x);
  vect_polarity_ = vp;
  stats_.errors += errors + oob;
  stats_.out_of_bounds += oob;
}

void Evt3Decoder::finish(std::vector<Event>& /*events*/, std::vector<TriggerEvent>& /*triggers*/) {
  if (carry_.size != 0) {
    ++stats_.errors;
    carry_.size = 0;
  }
}

void Evt3Decoder::reset() {
  stats_ = {};
  carry_ = {};
  time_high_ = 0;
  time_ = 0;
  time_low_ = 0;
  y_ = 0;
  base_x_ = 0;
  vect_polarity_ = Polarity::kOff;
  synced_ = false;
}

}  // namespace evfuse::io
