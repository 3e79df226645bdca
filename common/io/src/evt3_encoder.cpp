// EVT 3.0 encoder. Time: TIME_HIGH steps of at most 2047 (half the 12-bit range minus one) so
// that Evt3Decoder's wrap rule reconstructs the 64-bit time; TIME_LOW re-sent after each
// TIME_HIGH. Pixels: runs of strictly increasing x at the same (t, y, p) become VECT_BASE_X
// followed by VECT_12 / VECT_8 masks; isolated events become EVT_ADDR_X.

#include "evfuse/io/evt3_encoder.hpp"

#include <algorithm>

#include "evt3_format.hpp"

namespace evfuse::io {
namespace {

// The type field of each kind of word written (the payload is ORed in).
constexpr std::uint16_t kAddrYWord = detail::evt3::type_bits(detail::evt3::kAddrY);
constexpr std::uint16_t kAddrXWord = detail::evt3::type_bits(detail::evt3::kAddrX);
constexpr std::uint16_t kVectBaseXWord = detail::evt3::type_bits(detail::evt3::kVectBaseX);
constexpr std::uint16_t kVect12Word = detail::evt3::type_bits(detail::evt3::kVect12);
constexpr std::uint16_t kVect8Word = detail::evt3::type_bits(detail::evt3::kVect8);
constexpr std::uint16_t kTimeLowWord = detail::evt3::type_bits(detail::evt3::kTimeLow);
constexpr std::uint16_t kTimeHighWord = detail::evt3::type_bits(detail::evt3::kTimeHigh);
constexpr std::uint16_t kExtTriggerWord = detail::evt3::type_bits(detail::evt3::kExtTrigger);
static_assert(kAddrXWord == 0x2000 && kTimeHighWord == 0x8000 && kExtTriggerWord == 0xA000);

constexpr std::int64_t kMaxTimeHighStep = 2047;
constexpr std::uint16_t kCoordLimit = 2048;
constexpr std::uint16_t kVectorSpan = 12;

std::uint16_t pol_bit(Polarity p) noexcept { return p == Polarity::kOff ? 0 : 0x0800; }

bool same_group(const Event& a, const Event& b) noexcept {
  return a.t == b.t && a.y == b.y && (a.p == Polarity::kOff) == (b.p == Polarity::kOff);
}

}  // namespace

void Evt3Encoder::put(std::uint16_t word, std::vector<std::uint8_t>& out) {
  out.push_back(static_cast<std::uint8_t>(word & 0xFF));
  out.push_back(static_cast<std::uint8_t>(word >> 8));
  ++stats_.words;
}

bool Evt3Encoder::set_time(std::int64_t t, std::vector<std::uint8_t>& out) {
  if (t < 0) return false;
  const std::int64_t target = t >> 12;
  const auto low = static_cast<std::uint16_t>(t & 0xFFF);
  if (!started_) {
    time_high_ = std::min<std::int64_t>(target, 0xFFF);
    put(static_cast<std::uint16_t>(kTimeHighWord | time_high_), out);
    started_ = true;
    low_valid_ = false;
  }
  if (target < time_high_) {
    if (time_high_ - target > kMaxTimeHighStep) return false;
    time_high_ = target;
    put(static_cast<std::uint16_t>(kTimeHighWord | (time_high_ & 0xFFF)), out);
    low_valid_ = false;
  }
  while (time_high_ < target) {
    time_high_ += std::min(target - time_high_, kMaxTimeHighStep);
    put(static_cast<std::uint16_t>(kTimeHighWord | (time_high_ & 0xFFF)), out);
    low_valid_ = false;
  }
  if (!low_valid_ || time_low_ != low) {
    time_low_ = low;
    low_valid_ = true;
    put(static_cast<std::uint16_t>(kTimeLowWord | low), out);
  }
  return true;
}

void Evt3Encoder::put_y(std::uint16_t y, std::vector<std::uint8_t>& out) {
  if (y_valid_ && y_ == y) return;
  y_ = y;
  y_valid_ = true;
  put(static_cast<std::uint16_t>(kAddrYWord | y), out);
}

std::size_t Evt3Encoder::put_run(std::span<const Event> events, std::size_t first,
                                 std::vector<std::uint8_t>& out) {
  const Event& head = events[first];
  std::size_t last = first + 1;  // One past the candidates: same group, strictly increasing x.
  while (last < events.size() && same_group(events[last], head) &&
         events[last].x > events[last - 1].x && events[last].x < kCoordLimit) {
    ++last;
  }
  const bool vector = last - first >= 2 && events[first + 1].x < head.x + kVectorSpan;
  if (!vector) {
    put(static_cast<std::uint16_t>(kAddrXWord | pol_bit(head.p) | head.x), out);
    ++stats_.single_words;
    return first + 1;
  }
  put(static_cast<std::uint16_t>(kVectBaseXWord | pol_bit(head.p) | head.x), out);
  std::uint32_t base = head.x;
  std::size_t k = first;
  while (k < last && events[k].x < base + kVectorSpan) {
    std::uint32_t mask = 0;
    for (; k < last && events[k].x < base + kVectorSpan; ++k) mask |= 1u << (events[k].x - base);
    if (mask < 0x100) {
      put(static_cast<std::uint16_t>(kVect8Word | mask), out);
      base += 8;
    } else {
      put(static_cast<std::uint16_t>(kVect12Word | mask), out);
      base += kVectorSpan;
    }
    ++stats_.vector_words;
  }
  return k;
}

void Evt3Encoder::encode(std::span<const Event> events, std::span<const TriggerEvent> triggers,
                         std::vector<std::uint8_t>& out) {
  out.reserve(out.size() + 2 * events.size() + 4 * triggers.size() + 16);
  std::size_t i = 0;
  std::size_t j = 0;
  while (i < events.size() || j < triggers.size()) {
    if (j < triggers.size() && (i == events.size() || triggers[j].t <= events[i].t)) {
      const TriggerEvent& tr = triggers[j++];
      if (tr.channel >= 16 || tr.value > 1 || !set_time(tr.t.count(), out)) {
        ++stats_.dropped;
        continue;
      }
      put(static_cast<std::uint16_t>(kExtTriggerWord | (tr.channel << 8) | tr.value), out);
      continue;
    }
    const Event& e = events[i];
    if (e.x >= kCoordLimit || e.y >= kCoordLimit || !set_time(e.t.count(), out)) {
      ++stats_.dropped;
      ++i;
      continue;
    }
    put_y(e.y, out);
    i = put_run(events, i, out);
  }
}

void Evt3Encoder::reset() noexcept { *this = Evt3Encoder{}; }

std::string make_evt3_header(SensorSize geometry,
                             std::span<const std::pair<std::string, std::string>> extra) {
  const std::string w = std::to_string(geometry.width);
  const std::string h = std::to_string(geometry.height);
  std::string out = "% evt 3.0\n% format EVT3;height=";
  out.append(h).append(";width=").append(w).append("\n% geometry ");
  out.append(w).append("x").append(h).append("\n");
  for (const auto& [key, value] : extra)
    out.append("% ").append(key).append(" ").append(value).append("\n");
  out += "% end\n";
  return out;
}

std::vector<std::uint8_t> encode_evt3_file(SensorSize geometry, std::span<const Event> events,
                                           std::span<const TriggerEvent> triggers) {
  const std::string header = make_evt3_header(geometry);
  std::vector<std::uint8_t> out(header.begin(), header.end());
  Evt3Encoder encoder;
  encoder.encode(events, triggers, out);
  return out;
}

}  // namespace evfuse::io
