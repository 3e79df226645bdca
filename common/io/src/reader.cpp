#include "evfuse/io/reader.hpp"

#include <algorithm>
#include <limits>
#include <string>

namespace evfuse::io {
namespace {

HeaderStyle guess_style(const std::filesystem::path& path, std::optional<Format> format) {
  if (format) return header_style(*format);
  return header_style(format_from_extension(path.filename().string()));
}

Status check_dat(const FileHeader& header, const std::filesystem::path& path) {
  if (header.dat_event_size != 8) {
    return Error{"DAT file " + path.string() + ": event size " +
                 std::to_string(header.dat_event_size) +
                 " is not supported (Event2D/CD records are 8 bytes)"};
  }
  return {};
}

}  // namespace

namespace {

// open() of a FIFO blocks until a writer appears, beyond SIGTERM and --run-for; a device never
// ends. Recordings are regular files (live cameras are sources of their own).
Status require_regular_file(const std::filesystem::path& path) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(st))
    return Error{"event file " + path.string() + ": not found"};
  const char* kind = std::filesystem::is_directory(st)        ? "a directory"
                     : std::filesystem::is_fifo(st)           ? "a FIFO"
                     : std::filesystem::is_character_file(st) ? "a character device"
                     : std::filesystem::is_block_file(st)     ? "a block device"
                     : std::filesystem::is_socket(st)         ? "a socket"
                                                              : nullptr;
  if (kind == nullptr) return {};
  return Error{"event file " + path.string() + ": is " + kind +
               "; expected a regular recording file"};
}

}  // namespace

Status EventFileReader::open(const std::filesystem::path& path, std::optional<Format> format) {
  *this = EventFileReader{};
  if (format && *format == Format::kUnknown) format.reset();
  if (Status st = require_regular_file(path); !st) return st;
  file_.open(path, std::ios::binary);
  if (!file_) return Error{"cannot open event file " + path.string()};
  std::vector<std::uint8_t> head(kMaxHeaderBytes);
  file_.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(file_.gcount()));
  const bool whole_file = file_.eof();
  if (file_.bad()) return Error{"cannot read event file " + path.string()};

  auto parsed = parse_header(head, guess_style(path, format));
  if (!parsed) return Error{parsed.error().message + " (" + path.string() + ")"};
  header_ = std::move(parsed).value();
  if (header_.data_offset >= head.size() && !whole_file) {
    return Error{"event file " + path.string() + ": header longer than " +
                 std::to_string(kMaxHeaderBytes) + " bytes"};
  }
  format_ = format ? *format : header_.format;
  if (format_ == Format::kUnknown) format_ = format_from_extension(path.filename().string());
  if (format_ == Format::kUnknown) {
    const std::string why = header_.problems.empty() ? "no '% evt' or '% format' header field"
                                                     : "header field " + header_.problems.front();
    return Error{"event file " + path.string() + ": format unknown (" + why +
                 ", extension not recognised); pass a format (evt2, evt21, evt3, dat, text)"};
  }
  if (format_ == Format::kDat) {
    if (Status s = check_dat(header_, path); !s) return s;
  }
  decoder_ = make_decoder(format_, header_.geometry);
  return rewind();
}

Status EventFileReader::rewind() {
  if (!decoder_) return Error{"EventFileReader: no file open"};
  decoder_->reset();
  file_.clear();
  file_.seekg(static_cast<std::streamoff>(header_.data_offset));
  if (!file_) return Error{"EventFileReader: cannot seek to the event data"};
  eof_ = false;
  return {};
}

Result<std::size_t> EventFileReader::read_next(std::vector<Event>& events,
                                               std::vector<TriggerEvent>& triggers,
                                               std::size_t max_bytes) {
  if (!decoder_) return Error{"EventFileReader: no file open"};
  if (eof_) return std::size_t{0};
  buffer_.resize(std::max<std::size_t>(max_bytes, 1));
  file_.read(reinterpret_cast<char*>(buffer_.data()), static_cast<std::streamsize>(buffer_.size()));
  const auto n = static_cast<std::size_t>(file_.gcount());
  if (file_.bad()) return Error{"EventFileReader: read error"};
  decoder_->decode(std::span<const std::uint8_t>(buffer_.data(), n), events, triggers);
  if (file_.eof() || n == 0) {
    decoder_->finish(events, triggers);
    eof_ = true;
  }
  return n;
}

const DecodeStats& EventFileReader::stats() const noexcept {
  static const DecodeStats kEmpty{};
  return decoder_ ? decoder_->stats() : kEmpty;
}

Result<InspectSummary> inspect(const std::filesystem::path& path, std::optional<Format> format) {
  EventFileReader reader;
  if (Status s = reader.open(path, format); !s) return s.error();
  InspectSummary sum;
  sum.format = reader.format();
  sum.width = reader.geometry().width;
  sum.height = reader.geometry().height;
  std::vector<Event> events;
  std::vector<TriggerEvent> triggers;
  std::int64_t t_min = std::numeric_limits<std::int64_t>::max();
  std::int64_t t_max = std::numeric_limits<std::int64_t>::min();
  while (!reader.eof()) {
    events.clear();
    triggers.clear();
    auto n = reader.read_next(events, triggers);
    if (!n) return n.error();
    for (const Event& e : events) {
      const std::int64_t t = e.t.count();
      t_min = std::min(t_min, t);
      t_max = std::max(t_max, t);
      sum.sum_t_us += t;
      sum.sum_x += e.x;
      sum.sum_y += e.y;
      sum.on += e.p == Polarity::kOn ? 1 : 0;
    }
    sum.events += events.size();
    sum.triggers += triggers.size();
  }
  sum.off = sum.events - sum.on;
  if (sum.events != 0) {
    sum.t_min_us = t_min;
    sum.t_max_us = t_max;
  }
  sum.errors = reader.stats().errors;
  return sum;
}

}  // namespace evfuse::io
