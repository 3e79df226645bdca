// DAT Event2D payload: 8-byte records, u32 timestamp (us) then u32 with x in bits 0..13, y in
// bits 14..27 and polarity in bit 28.

#include "evfuse/io/dat_decoder.hpp"
#include "word_io.hpp"

namespace evfuse::io {

void DatDecoder::decode(std::span<const std::uint8_t> chunk, std::vector<Event>& events,
                        std::vector<TriggerEvent>& /*triggers*/) {
  stats_.bytes += chunk.size();
  const std::size_t before = events.size();
  detail::frame_words(carry_, chunk,
                      [&](const std::uint8_t* p, std::size_t n) { decode_records(p, n, events); });
  stats_.events += events.size() - before;
}

void DatDecoder::decode_records(const std::uint8_t* p, std::size_t n, std::vector<Event>& events) {
  constexpr std::uint32_t kFieldLimit = 1u << 14;
  const std::uint32_t max_x = detail::limit(geometry_.width, kFieldLimit);
  const std::uint32_t max_y = detail::limit(geometry_.height, kFieldLimit);
  detail::reserve_more(events, n);
  std::uint64_t oob = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto ts = detail::load_le<std::uint32_t>(p + 8 * i);
    const auto packed = detail::load_le<std::uint32_t>(p + 8 * i + 4);
    // 32-bit time: a backward jump of more than 2^31 us is a wrap.
    if (started_ && ts < last_t_ && last_t_ - ts > (1u << 31)) {
      wrap_base_ += std::int64_t{1} << 32;
      ++stats_.time_wraps;
    }
    started_ = true;
    last_t_ = ts;
    const std::uint32_t x = packed & 0x3FFF;
    const std::uint32_t y = (packed >> 14) & 0x3FFF;
    if (x < max_x && y < max_y) {
      events.push_back(Event{Microseconds{wrap_base_ + ts}, static_cast<std::uint16_t>(x),
                             static_cast<std::uint16_t>(y),
                             static_cast<Polarity>((packed >> 28) & 1)});
    } else {
      ++oob;
    }
  }
  stats_.errors += oob;
  stats_.out_of_bounds += oob;
}

void DatDecoder::finish(std::vector<Event>& /*events*/, std::vector<TriggerEvent>& /*triggers*/) {
  if (carry_.size != 0) {
    ++stats_.errors;
    carry_.size = 0;
  }
}

void DatDecoder::reset() {
  stats_ = {};
  carry_ = {};
  wrap_base_ = 0;
  last_t_ = 0;
  started_ = false;
}

}  // namespace evfuse::io
