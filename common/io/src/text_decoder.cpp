// Text events: `t x y p` per line.

#include <array>
#include <charconv>
#include <optional>

#include "evfuse/io/text_decoder.hpp"
#include "text_util.hpp"

namespace evfuse::io {
namespace {

constexpr bool is_separator(char c) noexcept {
  return c == ' ' || c == '\t' || c == ',' || c == '\r';
}

/// Splits a line into at most N+1 fields (the extra one flags too many fields).
template <std::size_t N>
std::size_t split(std::string_view line, std::array<std::string_view, N + 1>& out) {
  std::size_t count = 0;
  std::size_t i = 0;
  while (i < line.size() && count <= N) {
    while (i < line.size() && is_separator(line[i])) ++i;
    if (i == line.size()) break;
    const std::size_t start = i;
    while (i < line.size() && !is_separator(line[i])) ++i;
    out[count++] = line.substr(start, i - start);
  }
  return count;
}

std::optional<Polarity> parse_polarity(std::string_view s) {
  if (s == "1" || s == "+1") return Polarity::kOn;
  if (s == "0" || s == "-1") return Polarity::kOff;
  return std::nullopt;
}

}  // namespace

void TextDecoder::decode(std::span<const std::uint8_t> chunk, std::vector<Event>& events,
                         std::vector<TriggerEvent>& /*triggers*/) {
  stats_.bytes += chunk.size();
  const std::size_t before = events.size();
  const auto* data = reinterpret_cast<const char*>(chunk.data());
  const std::string_view text(data, chunk.size());
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::size_t stop = nl == std::string_view::npos ? text.size() : nl;
    const std::string_view piece = text.substr(pos, stop - pos);
    if (!overlong_ && line_.size() + piece.size() > kMaxLine) {
      overlong_ = true;
      line_.clear();
    }
    if (!overlong_) line_.append(piece);
    if (nl == std::string_view::npos) break;
    if (overlong_) {
      ++stats_.errors;
      overlong_ = false;
    } else {
      decode_line(line_, events);
    }
    line_.clear();
    pos = nl + 1;
  }
  stats_.events += events.size() - before;
}

void TextDecoder::decode_line(std::string_view line, std::vector<Event>& events) {
  line = detail::trim(line);
  if (line.empty() || line.front() == '#') return;
  std::array<std::string_view, 5> f;
  const std::size_t n = split<4>(line, f);
  const auto t = detail::parse_uint<std::uint64_t>(f[0]);
  const auto x = detail::parse_uint<std::uint32_t>(f[1]);
  const auto y = detail::parse_uint<std::uint32_t>(f[2]);
  const auto p = n == 4 ? parse_polarity(f[3]) : std::nullopt;
  const bool numeric = t && x && y && p && *t <= static_cast<std::uint64_t>(INT64_MAX);
  if (!numeric) {
    const bool header_like = !seen_data_ && (line.front() < '0' || line.front() > '9');
    seen_data_ = true;
    if (header_like) {
      ++stats_.skipped_words;
    } else {
      ++stats_.errors;
    }
    return;
  }
  seen_data_ = true;
  const std::uint32_t max_x = geometry_.width != 0 ? geometry_.width : 65536u;
  const std::uint32_t max_y = geometry_.height != 0 ? geometry_.height : 65536u;
  if (*x >= max_x || *y >= max_y) {
    ++stats_.errors;
    ++stats_.out_of_bounds;
    return;
  }
  events.push_back(Event{Microseconds{static_cast<std::int64_t>(*t)},
                         static_cast<std::uint16_t>(*x), static_cast<std::uint16_t>(*y), *p});
}

void TextDecoder::finish(std::vector<Event>& events, std::vector<TriggerEvent>& /*triggers*/) {
  if (overlong_) {
    ++stats_.errors;
  } else if (!line_.empty()) {
    const std::size_t before = events.size();
    decode_line(line_, events);  // A last line without '\n' is still a line.
    stats_.events += events.size() - before;
  }
  line_.clear();
  overlong_ = false;
}

void TextDecoder::reset() {
  stats_ = {};
  line_.clear();
  overlong_ = false;
  seen_data_ = false;
}

}  // namespace evfuse::io
