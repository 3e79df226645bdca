#include "playback/export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "evfuse/detect/class_map.hpp"
#include "evfuse/io/evt3_encoder.hpp"
#include "evfuse/io/mcap.hpp"
#include "evfuse/io/openlabel.hpp"
#include "evfuse/wire/cdr.hpp"
#include "evfuse/wire/detections.hpp"
#include "evfuse/wire/event_packet.hpp"
#include "evfuse/wire/extrinsic.hpp"
#include "evfuse/wire/health.hpp"
#include "evfuse/wire/image.hpp"
#include "playback/records.hpp"

namespace evfuse::playback {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

std::int64_t stamp_us(const wire::Meta& m) {
  return std::chrono::duration_cast<Microseconds>(m.stamp.time_since_epoch()).count();
}

/// @brief One export format: consume() per message, finish() at the end.
class Sink {
 public:
  virtual ~Sink() = default;
  /// @brief False when the payload did not decode (counted, skipped).
  virtual bool consume(std::span<const std::byte> cdr, ExportReport& r) = 0;
  virtual Status finish(ExportReport& r) = 0;
};

/// @brief Common-clock stamps -> event sensor time, from every packet's (stamp, t_begin):
/// interpolated between the packets around a stamp (any replay speed), at rate 1 after the last.
class SensorClock {
 public:
  void add(std::int64_t stamp_us, Microseconds t_begin) {
    anchors_.emplace_back(stamp_us, t_begin.count());
  }
  void sort() { std::sort(anchors_.begin(), anchors_.end()); }
  bool empty() const { return anchors_.empty(); }
  std::optional<std::int64_t> to_sensor(std::int64_t stamp_us) const {
    auto next = std::upper_bound(anchors_.begin(), anchors_.end(),
                                 std::pair{stamp_us, std::numeric_limits<std::int64_t>::max()});
    if (next == anchors_.begin()) return std::nullopt;
    const auto& [s0, t0] = *(next - 1);
    if (next == anchors_.end() || next->first == s0) return t0 + (stamp_us - s0);
    const double rate = double(next->second - t0) / double(next->first - s0);
    return t0 + std::llround(rate * double(stamp_us - s0));
  }

 private:
  std::vector<std::pair<std::int64_t, std::int64_t>> anchors_;  ///< (stamp us, sensor us)
};

class PngSink final : public Sink {
 public:
  PngSink(fs::path dir, std::optional<SensorClock> clock)
      : dir_(std::move(dir)), csv_(dir_ / "timestamps.csv"), clock_(std::move(clock)) {
    csv_ << "frame,t_us\n";
  }
  bool consume(std::span<const std::byte> cdr, ExportReport& r) override {
    if (!wire::decode_cdr(cdr, *msg_)) return false;
    cv::Mat image;
    if (wire::from_msg(*msg_, image) != wire::ImageCheck::kOk) return false;
    std::optional<std::int64_t> t = stamp_us(wire::meta_of(*msg_).meta);
    if (clock_) t = clock_->to_sensor(*t);
    if (!t) {
      ++r.unmapped;
      return true;
    }
    char name[32];
    std::snprintf(name, sizeof name, "%06llu.png", static_cast<unsigned long long>(r.messages));
    if (!cv::imwrite((dir_ / name).string(), image)) {
      error_ = "cannot write " + (dir_ / name).string();
      return false;
    }
    csv_ << name << "," << *t << "\n";
    return true;
  }
  Status finish(ExportReport& r) override {
    csv_.close();
    if (!error_.empty()) return Error{error_};
    if (!csv_) return Error{"cannot write " + (dir_ / "timestamps.csv").string()};
    r.files = {dir_};
    return {};
  }

 private:
  fs::path dir_;
  std::ofstream csv_;
  std::unique_ptr<wire::ImageMsg> msg_ = std::make_unique<wire::ImageMsg>();
  std::string error_;
  std::optional<SensorClock> clock_;
};

class Evt3Sink final : public Sink {
 public:
  explicit Evt3Sink(fs::path path) : path_(std::move(path)) {}
  bool consume(std::span<const std::byte> cdr, ExportReport& r) override {
    if (!wire::decode_cdr(cdr, *msg_)) return false;
    events_.clear();
    const auto info = wire::from_msg(*msg_, events_);
    if (!info) return false;
    if (!geometry_) geometry_ = info->geometry;
    encoder_.encode(events_, {}, body_);
    r.events += events_.size();
    return true;
  }
  Status finish(ExportReport& r) override {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    const std::string header = io::make_evt3_header(geometry_.value_or(SensorSize{}), {});
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    out.write(reinterpret_cast<const char*>(body_.data()),
              static_cast<std::streamsize>(body_.size()));
    if (!out) return Error{"cannot write " + path_.string()};
    if (encoder_.stats().dropped > 0) {
      return Error{path_.string() + ": " + std::to_string(encoder_.stats().dropped) +
                   " events not representable in EVT 3.0"};
    }
    r.files = {path_};
    return {};
  }

 private:
  fs::path path_;
  std::unique_ptr<wire::EventPacketMsg> msg_ = std::make_unique<wire::EventPacketMsg>();
  std::vector<Event> events_;
  std::optional<SensorSize> geometry_;
  io::Evt3Encoder encoder_;
  std::vector<std::uint8_t> body_;
};

/// @brief Detection or fused-object lists as OpenLABEL, one frame per message (key = index).
class OpenLabelSink final : public Sink {
 public:
  OpenLabelSink(fs::path path, bool fused, detect::ClassMap classes)
      : path_(std::move(path)), fused_(fused), classes_(std::move(classes)) {
    labels_.annotator = "evfuse mcap export";
    labels_.coordinate_frame = "rgb";
  }
  bool consume(std::span<const std::byte> cdr, ExportReport& r) override {
    io::LabelFrame f;
    if (fused_) {
      if (!wire::decode_cdr(cdr, *objects_)) return false;
      const auto list = wire::from_msg(*objects_);
      if (!list) return false;
      f = label_frame(list->meta, r.messages);
      for (const FusedObject& o : list->objects) {
        f.objects.push_back(fused_label(o, classes_, f.objects.size()));
      }
    } else {
      if (!wire::decode_cdr(cdr, *detections_)) return false;
      const auto list = wire::from_msg(*detections_);
      if (!list) return false;
      f = label_frame(list->meta, r.messages);
      for (const Detection& d : list->detections) {
        f.objects.push_back(detection_label(d, classes_, f.objects.size()));
      }
    }
    labels_.frames.push_back(std::move(f));
    return true;
  }
  Status finish(ExportReport& r) override {
    if (Status s = io::write_openlabel(path_, labels_); !s) return s;
    r.files = {path_};
    return {};
  }

 private:
  fs::path path_;
  bool fused_;
  detect::ClassMap classes_;
  io::LabelFile labels_;
  std::unique_ptr<wire::FusedObjectsMsg> objects_ = std::make_unique<wire::FusedObjectsMsg>();
  std::unique_ptr<wire::DetectionsMsg> detections_ = std::make_unique<wire::DetectionsMsg>();
};

/// @brief Health, calibration and trigger samples as JSON lines.
class JsonlSink final : public Sink {
 public:
  JsonlSink(fs::path path, wire::MsgType type) : path_(std::move(path)), type_(type), out_(path_) {}
  bool consume(std::span<const std::byte> cdr, ExportReport&) override {
    const auto j = decode(cdr);
    if (!j) return false;
    out_ << j->dump() << "\n";
    return true;
  }
  Status finish(ExportReport& r) override {
    out_.close();
    if (!out_) return Error{"cannot write " + path_.string()};
    r.files = {path_};
    return {};
  }

 private:
  std::optional<json> decode(std::span<const std::byte> cdr) {
    if (type_ == wire::MsgType::kHealth) {
      wire::HealthMsg m;
      if (!wire::decode_cdr(cdr, m)) return std::nullopt;
      return health_json(wire::from_msg(m));
    }
    if (type_ == wire::MsgType::kExtrinsic) {
      wire::ExtrinsicMsg m;
      if (!wire::decode_cdr(cdr, m)) return std::nullopt;
      return extrinsic_json(wire::from_msg(m.header()), wire::from_msg(m));
    }
    auto m = std::make_unique<wire::TriggerPacketMsg>();
    if (!wire::decode_cdr(cdr, *m)) return std::nullopt;
    std::vector<TriggerEvent> edges;
    const auto meta = wire::from_msg(*m, edges);
    if (!meta) return std::nullopt;
    json list = json::array();
    for (const TriggerEvent& e : edges) {
      list.push_back({{"t_us", e.t.count()}, {"channel", e.channel}, {"value", e.value}});
    }
    return json{{"header", meta_json(*meta)}, {"edges", list}};
  }

  fs::path path_;
  wire::MsgType type_;
  std::ofstream out_;
};

/// @brief The event topic's packets of `o.sensor_clock` as a SensorClock.
Result<SensorClock> read_sensor_clock(const io::mcap::Reader& reader, const ExportOptions& o) {
  bool found = false;
  for (const auto& [id, c] : reader.info().channels) {
    const auto schema = reader.info().schemas.find(c.channel.schema_id);
    if (c.channel.topic == o.sensor_clock && schema != reader.info().schemas.end() &&
        wire::msg_type_from_name(schema->second.name) == wire::MsgType::kEventPacket) {
      found = true;
    }
  }
  if (!found) {
    return Error{"--sensor-clock: " + o.file.string() + " has no event-packet channel '" +
                 o.sensor_clock + "'"};
  }
  SensorClock clock;
  auto msg = std::make_unique<wire::EventPacketMsg>();
  std::vector<Event> events;
  io::mcap::ReadOptions ro;
  ro.topics = {o.sensor_clock};
  auto read = reader.read(ro, [&](const io::mcap::MessageRecord& m) {
    events.clear();
    if (!wire::decode_cdr(m.data, *msg)) return true;
    if (const auto info = wire::from_msg(*msg, events))
      clock.add(stamp_us(info->meta), info->t_begin);
    return true;
  });
  if (!read) return read.error();
  if (clock.empty()) return Error{"--sensor-clock '" + o.sensor_clock + "': no readable packet"};
  clock.sort();
  return clock;
}

Result<std::unique_ptr<Sink>> make_sink(const ExportOptions& o, const io::mcap::Reader& reader,
                                        wire::MsgType type, ExportReport& r) {
  if (!o.sensor_clock.empty() && type != wire::MsgType::kImage) {
    return Error{"--sensor-clock: only for image topics ('" + o.topic + "' is " +
                 std::string(wire::msg_type_info(type).name) + ")"};
  }
  switch (type) {
    case wire::MsgType::kImage: {
      r.format = "png";
      std::optional<SensorClock> clock;
      if (!o.sensor_clock.empty()) {
        auto c = read_sensor_clock(reader, o);
        if (!c) return c.error();
        clock = std::move(*c);
      }
      return std::unique_ptr<Sink>(new PngSink(o.out_dir, std::move(clock)));
    }
    case wire::MsgType::kEventPacket:
      r.format = "evt3";
      return std::unique_ptr<Sink>(new Evt3Sink(o.out_dir / "events.raw"));
    case wire::MsgType::kDetectionList:
    case wire::MsgType::kFusedObjectList: {
      auto classes = o.class_map.empty() ? Result<detect::ClassMap>(detect::ClassMap::tumtraf())
                                         : detect::ClassMap::load(o.class_map);
      if (!classes) return classes.error();
      r.format = "openlabel";
      return std::unique_ptr<Sink>(new OpenLabelSink(
          o.out_dir / "objects.json", type == wire::MsgType::kFusedObjectList, classes.value()));
    }
    default:
      r.format = "jsonl";
      return std::unique_ptr<Sink>(new JsonlSink(o.out_dir / "messages.jsonl", type));
  }
}

}  // namespace

Result<ExportReport> export_topic(const ExportOptions& o) {
  auto reader = io::mcap::Reader::open(o.file);
  if (!reader) return reader.error();
  const io::mcap::ChannelInfo* channel = nullptr;
  for (const auto& [id, c] : reader->info().channels) {
    if (c.channel.topic == o.topic) channel = &c;
  }
  if (channel == nullptr) return Error{o.file.string() + ": no channel '" + o.topic + "'"};
  const auto schema = reader->info().schemas.find(channel->channel.schema_id);
  const auto type = schema == reader->info().schemas.end()
                        ? std::nullopt
                        : wire::msg_type_from_name(schema->second.name);
  if (!type) return Error{o.file.string() + ": channel '" + o.topic + "' has no evfuse schema"};
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) return Error{"cannot create " + o.out_dir.string() + ": " + ec.message()};
  ExportReport r;
  r.topic = o.topic;
  r.type = std::string(wire::msg_type_info(*type).name);
  auto sink = make_sink(o, *reader, *type, r);
  if (!sink) return sink.error();
  io::mcap::ReadOptions ro;
  ro.topics = {o.topic};
  auto read = reader->read(ro, [&](const io::mcap::MessageRecord& m) {
    if ((*sink)->consume(m.data, r)) {
      ++r.messages;
    } else {
      ++r.errors;
    }
    return true;
  });
  if (!read) return read.error();
  if (Status s = (*sink)->finish(r); !s) return s.error();
  return r;
}

}  // namespace evfuse::playback
