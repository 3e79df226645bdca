// recover(): reads every readable message of a (possibly truncated) MCAP file and writes them
// with Writer into a complete, indexed file. Schemas and channels are added in id order, so the
// ids of a file written by Writer are kept; channels first met inside chunks are added when
// their first message arrives.

#include <map>

#include "evfuse/io/mcap.hpp"

namespace evfuse::io::mcap {
namespace {

/// Maps the input's schema and channel ids to the output's, adding them on first use.
class IdMap {
 public:
  explicit IdMap(Writer& writer) : writer_(writer) {}

  Result<std::uint16_t> schema(const Schema& s) {
    if (auto it = schemas_.find(s.id); it != schemas_.end()) return it->second;
    auto id = writer_.add_schema(s.name, s.encoding, s.data);
    if (id.ok()) schemas_.emplace(s.id, *id);
    return id;
  }

  Result<std::uint16_t> channel(const Channel& c, const Schema* schema) {
    if (auto it = channels_.find(c.id); it != channels_.end()) return it->second;
    std::uint16_t schema_id = 0;
    if (schema != nullptr) {
      auto s = this->schema(*schema);
      if (!s.ok()) return s.error();
      schema_id = *s;
    }
    auto id = writer_.add_channel(schema_id, c.topic, c.message_encoding, c.metadata);
    if (id.ok()) channels_.emplace(c.id, *id);
    return id;
  }

 private:
  Writer& writer_;
  std::map<std::uint16_t, std::uint16_t> schemas_;
  std::map<std::uint16_t, std::uint16_t> channels_;
};

}  // namespace

Result<RecoverReport> recover(const std::filesystem::path& in, const std::filesystem::path& out,
                              const WriterOptions& options) {
  auto reader = Reader::open(in);
  if (!reader.ok()) return reader.error();
  auto writer = Writer::open(out, options);
  if (!writer.ok()) return writer.error();
  Writer& w = **writer;
  IdMap ids(w);
  const FileInfo& info = reader->info();
  for (const auto& [id, schema] : info.schemas) {
    if (auto s = ids.schema(schema); !s.ok()) return s.error();
  }
  for (const auto& [id, ci] : info.channels) {
    auto it = info.schemas.find(ci.channel.schema_id);
    const Schema* schema = it == info.schemas.end() ? nullptr : &it->second;
    if (auto c = ids.channel(ci.channel, schema); !c.ok()) return c.error();
  }
  Status failure;
  auto read = reader->read({}, [&](const MessageRecord& m) {
    auto channel = ids.channel(*m.channel, m.schema);
    if (!channel.ok()) {
      failure = channel.error();
      return false;
    }
    MessageView view;
    view.channel_id = *channel;
    view.sequence = m.sequence;
    view.log_time = m.log_time;
    view.publish_time = m.publish_time;
    view.data = m.data;
    failure = w.write(view);
    return failure.ok();
  });
  if (!read.ok()) return read.error();
  if (!failure.ok()) return failure.error();
  if (Status s = w.close(); !s.ok()) return s.error();
  RecoverReport report;
  report.messages = w.stats().messages;
  report.chunks = w.stats().chunks;
  report.input_truncated = info.truncated;
  report.skipped_bytes = info.skipped_bytes;
  return report;
}

}  // namespace evfuse::io::mcap
