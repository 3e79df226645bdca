#pragma once
/// @file
/// @brief Streaming decoder of text events (`t x y p` per line).
///
/// Conventions and the common interface: evfuse/io/decoder.hpp.

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "evfuse/core/event.hpp"
#include "evfuse/io/decoder.hpp"

namespace evfuse::io {

/// @brief Text events: one `t x y p` per line (t in us, integers; separated by spaces, tabs or
/// commas; p is 0/1, or -1 for OFF). Empty lines and lines starting with '#' are ignored; a first
/// non-numeric line is taken as a column header (skipped_words); other malformed lines are errors.
class TextDecoder final : public Decoder {
 public:
  explicit TextDecoder(SensorSize geometry = {}) noexcept : Decoder(geometry) {}
  void decode(std::span<const std::uint8_t> chunk, std::vector<Event>& events,
              std::vector<TriggerEvent>& triggers) override;
  void finish(std::vector<Event>& events, std::vector<TriggerEvent>& triggers) override;
  void reset() override;
  Format format() const noexcept override { return Format::kText; }

  /// @brief Longest accepted line; longer lines are one error each.
  static constexpr std::size_t kMaxLine = 256;

 private:
  void decode_line(std::string_view line, std::vector<Event>& events);
  std::string line_;
  bool overlong_ = false;
  bool seen_data_ = false;
};

}  // namespace evfuse::io
