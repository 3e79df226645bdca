// EVT 2.0 and EVT 2.1 decoders. Types (top 4 bits): 0x0 CD_OFF, 0x1 CD_ON, 0x8 EVT_TIME_HIGH,
// 0xA EXT_TRIGGER, 0xE OTHERS, 0xF CONTINUED (EVT 2.0 only); the others are reserved (errors).

#include <bit>

#include "evfuse/io/evt21_decoder.hpp"
#include "evfuse/io/evt2_decoder.hpp"
#include "word_io.hpp"

namespace evfuse::io {
namespace {

enum : std::uint32_t {
  kCdOff = 0x0,
  kCdOn = 0x1,
  kTimeHigh = 0x8,
  kExtTrigger = 0xA,
  kOthers = 0xE,
  kContinued = 0xF,
};

template <class Carry>
void finish_carry(Carry& carry, DecodeStats& stats) {
  if (carry.size != 0) {
    ++stats.errors;
    carry.size = 0;
  }
}

}  // namespace

// ---------------------------------------------------------------------------------- EVT 2.0

void Evt2Decoder::decode(std::span<const std::uint8_t> chunk, std::vector<Event>& events,
                         std::vector<TriggerEvent>& triggers) {
  detail::decode_chunk(
      carry_, chunk, stats_, events, triggers,
      [&](const std::uint8_t* p, std::size_t n) { decode_words(p, n, events, triggers); });
}

void Evt2Decoder::decode_words(const std::uint8_t* p, std::size_t n, std::vector<Event>& events,
                               std::vector<TriggerEvent>& triggers) {
  std::size_t i = detail::sync_to_time_high<std::uint32_t>(p, n, kTimeHigh, synced_, stats_);
  const std::uint32_t max_x = detail::limit(geometry_.width, detail::kCoordLimit);
  const std::uint32_t max_y = detail::limit(geometry_.height, detail::kCoordLimit);
  detail::reserve_more(events, n - i);
  std::int64_t base = time_high_ << 6;
  std::uint64_t errors = 0;
  std::uint64_t oob = 0;
  for (; i < n; ++i) {
    const auto w = detail::load_le<std::uint32_t>(p + 4 * i);
    switch (w >> 28) {
      case kCdOff:
      case kCdOn: {
        const std::uint32_t x = (w >> 11) & 0x7FF;
        const std::uint32_t y = w & 0x7FF;
        if (x < max_x && y < max_y) {
          events.push_back(Event{Microseconds{base | ((w >> 22) & 0x3F)},
                                 static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y),
                                 static_cast<Polarity>(w >> 28)});
        } else {
          ++oob;
        }
        break;
      }
      case kTimeHigh:
        time_high_ = detail::extend_time_high<28>(time_high_, w & 0x0FFFFFFFu, stats_.time_wraps);
        base = time_high_ << 6;
        break;
      case kExtTrigger:
        triggers.push_back(TriggerEvent{Microseconds{base | ((w >> 22) & 0x3F)},
                                        static_cast<std::uint8_t>((w >> 8) & 0x1F),
                                        static_cast<std::uint8_t>(w & 1)});
        break;
      case kOthers:
      case kContinued:
        break;
      default:
        ++errors;
        break;
    }
  }
  stats_.errors += errors + oob;
  stats_.out_of_bounds += oob;
}

void Evt2Decoder::finish(std::vector<Event>& /*events*/, std::vector<TriggerEvent>& /*triggers*/) {
  finish_carry(carry_, stats_);
}

void Evt2Decoder::reset() {
  stats_ = {};
  carry_ = {};
  time_high_ = 0;
  synced_ = false;
}

// ---------------------------------------------------------------------------------- EVT 2.1

void Evt21Decoder::decode(std::span<const std::uint8_t> chunk, std::vector<Event>& events,
                          std::vector<TriggerEvent>& triggers) {
  detail::decode_chunk(
      carry_, chunk, stats_, events, triggers,
      [&](const std::uint8_t* p, std::size_t n) { decode_words(p, n, events, triggers); });
}

void Evt21Decoder::decode_words(const std::uint8_t* p, std::size_t n, std::vector<Event>& events,
                                std::vector<TriggerEvent>& triggers) {
  std::size_t i = detail::sync_to_time_high<std::uint64_t>(p, n, kTimeHigh, synced_, stats_);
  const std::uint32_t max_x = detail::limit(geometry_.width, detail::kCoordLimit);
  const std::uint32_t max_y = detail::limit(geometry_.height, detail::kCoordLimit);
  constexpr std::size_t kBlock = 256;
  std::int64_t base = time_high_ << 6;
  std::uint64_t errors = 0;
  std::uint64_t oob = 0;
  while (i < n) {
    const std::size_t end = std::min(n, i + kBlock);
    detail::reserve_more(events, (end - i) * 32);
    for (; i < end; ++i) {
      const auto w = detail::load_le<std::uint64_t>(p + 8 * i);
      const auto hi = static_cast<std::uint32_t>(w >> 32);
      switch (hi >> 28) {
        case kCdOff:
        case kCdOn: {
          const Microseconds t{base | ((hi >> 22) & 0x3F)};
          const std::uint32_t x0 = (hi >> 11) & 0x7FF;
          const std::uint32_t y = hi & 0x7FF;
          const auto pol = static_cast<Polarity>(hi >> 28);
          auto mask = static_cast<std::uint32_t>(w);
          while (mask != 0) {
            const auto x = x0 + static_cast<std::uint32_t>(std::countr_zero(mask));
            mask &= mask - 1;
            if (x < max_x && y < max_y) {
              events.push_back(
                  Event{t, static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), pol});
            } else {
              ++oob;
            }
          }
          break;
        }
        case kTimeHigh:
          time_high_ =
              detail::extend_time_high<28>(time_high_, hi & 0x0FFFFFFFu, stats_.time_wraps);
          base = time_high_ << 6;
          break;
        case kExtTrigger:
          triggers.push_back(TriggerEvent{Microseconds{base | ((hi >> 22) & 0x3F)},
                                          static_cast<std::uint8_t>((hi >> 8) & 0x1F),
                                          static_cast<std::uint8_t>(hi & 1)});
          break;
        case kOthers:
          break;
        default:
          ++errors;
          break;
      }
    }
  }
  stats_.errors += errors + oob;
  stats_.out_of_bounds += oob;
}

void Evt21Decoder::finish(std::vector<Event>& /*events*/, std::vector<TriggerEvent>& /*triggers*/) {
  finish_carry(carry_, stats_);
}

void Evt21Decoder::reset() {
  stats_ = {};
  carry_ = {};
  time_high_ = 0;
  synced_ = false;
}

}  // namespace evfuse::io
