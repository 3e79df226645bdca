// libFuzzer target: the MCAP reader on arbitrary bytes (written to a scratch file, since Reader
// reads paths). open(), read() (all, and filtered by topic and time) must not crash; whatever
// opens must recover() into a file that opens with a summary and holds the same messages.

#include <stdlib.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "evfuse/io/mcap.hpp"

namespace {

namespace fs = std::filesystem;
namespace mcap = evfuse::io::mcap;

fs::path scratch_dir() {
  const fs::path base = fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
  std::string tmpl = (base / "fuzz-mcap-XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr) __builtin_trap();
  return tmpl;
}

/// Message count and a checksum of every delivered message (ASan sees each data byte read).
struct Digest {
  std::uint64_t messages = 0;
  std::uint64_t sum = 0;
  bool operator==(const Digest&) const = default;
};

Digest digest(const mcap::Reader& reader, const mcap::ReadOptions& options) {
  Digest d;
  auto r = reader.read(options, [&](const mcap::MessageRecord& m) {
    // Topics, not ids: recover() renumbers channels.
    for (const char c : m.channel->topic) d.sum = d.sum * 31 + static_cast<std::uint8_t>(c);
    d.sum = d.sum * 31 + m.sequence + evfuse::to_wire_ns(m.log_time);
    for (const std::byte b : m.data) d.sum = d.sum * 131 + static_cast<std::uint8_t>(b);
    ++d.messages;
    return true;
  });
  if (!r.ok() || r->messages != d.messages) __builtin_trap();
  return d;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fs::path dir = scratch_dir();
  const fs::path in = dir / "in.mcap";
  const fs::path out = dir / "out.mcap";
  {
    std::ofstream f(in, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  auto reader = mcap::Reader::open(in);
  if (!reader.ok()) return 0;
  const Digest all = digest(*reader, {});
  const mcap::FileInfo& info = reader->info();
  mcap::ReadOptions filtered;
  if (!info.channels.empty()) filtered.topics.insert(info.channels.begin()->second.channel.topic);
  if (info.start && info.end) {
    // Unsigned: hostile times span the whole 64-bit range.
    filtered.start = evfuse::from_wire_ns(evfuse::to_wire_ns(*info.start) / 2 +
                                          evfuse::to_wire_ns(*info.end) / 2);
    filtered.end = info.end;
  }
  if (digest(*reader, filtered).messages > all.messages) __builtin_trap();

  mcap::WriterOptions options;
  options.compression = size % 2 == 0 ? mcap::Compression::kNone : mcap::Compression::kZstd;
  options.chunk_size = 512;
  auto report = mcap::recover(in, out, options);
  if (!report.ok() || report->messages != all.messages) __builtin_trap();
  auto again = mcap::Reader::open(out);
  if (!again.ok() || !again->info().has_summary || again->info().truncated ||
      again->info().messages != all.messages || !(digest(*again, {}) == all)) {
    __builtin_trap();
  }
  return 0;
}
