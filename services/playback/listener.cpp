#include "playback/listener.hpp"

#include <algorithm>
#include <memory>
#include <ostream>

#include <nlohmann/json.hpp>

#include "evfuse/dds/participant.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/dds/waitset.hpp"
#include "evfuse/detect/class_map.hpp"
#include "evfuse/io/openlabel.hpp"
#include "evfuse/wire/cdr.hpp"
#include "evfuse/wire/detections.hpp"
#include "evfuse/wire/extrinsic.hpp"
#include "evfuse/wire/health.hpp"
#include "playback/records.hpp"

namespace evfuse::playback {

namespace {

using json = nlohmann::ordered_json;

double ms(Nanoseconds d) { return std::chrono::duration<double, std::milli>(d).count(); }

/// @brief Shared by every input: output streams, OpenLABEL frames, class names.
struct Context {
  std::ostream& lines;
  bool json_lines;
  bool openlabel;
  detect::ClassMap classes;
  io::LabelFile labels;
};

json box_json(const Box& b) { return {{"x", b.x}, {"y", b.y}, {"w", b.width}, {"h", b.height}}; }

/// @brief The JSON line of one sample (and its OpenLABEL frame); its header for the latency.
struct Decoded {
  wire::Meta meta;
  json line;
};

Decoded decode(const wire::FusedObjectsMsg& m, Context& c) {
  const auto list = wire::from_msg(m);
  if (!list) return {wire::from_msg(m.header()), json{{"error", "malformed list"}}};
  json objects = json::array();
  io::LabelFrame f = label_frame(list->meta, c.labels.frames.size());
  for (const FusedObject& o : list->objects) {
    objects.push_back({{"track_id", o.track_id},
                       {"class", c.classes.name(static_cast<int>(o.class_id))},
                       {"score", o.score},
                       {"box", box_json(o.box)},
                       {"vx", o.vx},
                       {"vy", o.vy},
                       {"sources", o.sources},
                       {"age", o.age}});
    f.objects.push_back(fused_label(o, c.classes, f.objects.size()));
  }
  if (c.openlabel) c.labels.frames.push_back(std::move(f));
  return {list->meta, json{{"header", meta_json(list->meta)}, {"objects", objects}}};
}

Decoded decode(const wire::DetectionsMsg& m, Context& c) {
  const auto list = wire::from_msg(m);
  if (!list) return {wire::from_msg(m.header()), json{{"error", "malformed list"}}};
  json dets = json::array();
  for (const Detection& d : list->detections) {
    dets.push_back({{"class", c.classes.name(static_cast<int>(d.class_id))},
                    {"score", d.score},
                    {"box", box_json(d.box)}});
  }
  return {list->meta,
          json{{"header", meta_json(list->meta)}, {"source", list->source}, {"detections", dets}}};
}

Decoded decode(const wire::HealthMsg& m, Context&) {
  const wire::HealthReport h = wire::from_msg(m);
  return {h.meta, health_json(h)};
}

Decoded decode(const wire::ExtrinsicMsg& m, Context&) {
  const wire::Meta meta = wire::from_msg(m.header());
  return {meta, extrinsic_json(meta, wire::from_msg(m))};
}

class Input {
 public:
  Input(std::string topic, std::string type) : stats_{std::move(topic), std::move(type)} {}
  virtual ~Input() = default;
  virtual std::size_t attach(dds::WaitSet& ws) = 0;
  virtual std::uint64_t take(Context& c) = 0;
  TopicListenStats finish(double seconds) {
    TopicListenStats s = stats_;
    s.rate_hz = seconds > 0 ? static_cast<double>(s.received) / seconds : 0;
    if (!latencies_.empty()) {
      std::sort(latencies_.begin(), latencies_.end());
      auto at = [this](double q) {
        return latencies_[std::min(
            latencies_.size() - 1,
            static_cast<std::size_t>(q * static_cast<double>(latencies_.size())))];
      };
      s.latency_p50_ms = at(0.5);
      s.latency_p99_ms = at(0.99);
      s.latency_max_ms = latencies_.back();
    }
    return s;
  }
  const TopicListenStats& stats() const { return stats_; }

 protected:
  void count(const Decoded& d, Context& c) {
    ++stats_.received;
    const double latency = ms(CommonClock::now() - d.meta.stamp);
    if (latencies_.size() < (1u << 20)) latencies_.push_back(latency);
    if (!c.json_lines) return;
    json line = {{"topic", stats_.topic}, {"latency_ms", latency}};
    line.update(d.line);
    c.lines << line.dump() << "\n";
  }

 private:
  TopicListenStats stats_;
  std::vector<double> latencies_;
};

template <class PubSubType>
class TypedInput final : public Input {
 public:
  TypedInput(std::string topic, std::string type, dds::Subscriber<PubSubType> sub)
      : Input(std::move(topic), std::move(type)), sub_(std::move(sub)) {}
  std::size_t attach(dds::WaitSet& ws) override { return ws.attach(sub_); }
  std::uint64_t take(Context& c) override {
    auto batch = sub_.take(64);
    for (std::size_t i = 0; i < batch->size(); ++i) count(decode((*batch)[i], c), c);
    return batch->size();
  }

 private:
  dds::Subscriber<PubSubType> sub_;
};

template <class PubSubType>
Result<std::unique_ptr<Input>> make(const std::shared_ptr<dds::Participant>& p,
                                    const wire::TopicSpec& spec) {
  const wire::MsgTypeInfo& info = wire::msg_type_info(spec.type);
  auto sub = dds::Subscriber<PubSubType>::create(p, spec.topic, std::string(info.reader_profile));
  if (!sub) return sub.error();
  return std::unique_ptr<Input>(
      new TypedInput<PubSubType>(spec.topic, std::string(info.name), std::move(sub.value())));
}

Result<std::unique_ptr<Input>> make_input(const std::shared_ptr<dds::Participant>& p,
                                          const wire::TopicSpec& spec) {
  switch (spec.type) {
    case wire::MsgType::kFusedObjectList:
      return make<wire::FusedObjectsTopic>(p, spec);
    case wire::MsgType::kDetectionList:
      return make<wire::DetectionsTopic>(p, spec);
    case wire::MsgType::kHealth:
      return make<wire::HealthTopic>(p, spec);
    case wire::MsgType::kExtrinsic:
      return make<wire::ExtrinsicTopic>(p, spec);
    default:
      return Error{"topic '" + spec.topic + "' carries " +
                   std::string(wire::msg_type_info(spec.type).name) +
                   ": listen takes objects, detections, calibration and health (images and "
                   "events stay on the roadside unit; record them there)"};
  }
}

void print_status(std::ostream& out, const std::vector<std::unique_ptr<Input>>& inputs,
                  double seconds) {
  out << "listen: " << static_cast<int>(seconds) << " s";
  for (const auto& in : inputs) {
    out << "  " << in->stats().topic << " " << in->stats().received;
  }
  out << std::endl;
}

}  // namespace

Result<ListenReport> listen(const ListenOptions& o, const std::function<bool()>& stop,
                            std::ostream& lines, std::ostream* status) {
  std::vector<wire::TopicSpec> specs;
  const std::vector<std::string> names =
      o.topics.empty() ? std::vector<std::string>{"evfuse/fusion/objects", "evfuse/health"}
                       : o.topics;
  for (const std::string& t : names) {
    auto s = wire::parse_topic_spec(t);
    if (!s) return s.error();
    specs.push_back(s.value());
  }
  auto classes = o.class_map.empty() ? Result<detect::ClassMap>(detect::ClassMap::tumtraf())
                                     : detect::ClassMap::load(o.class_map);
  if (!classes) return classes.error();
  auto participant =
      dds::Participant::create({o.domain, o.profiles, o.participant_profile, "evfuse-listen"});
  if (!participant) return participant.error();
  std::vector<std::unique_ptr<Input>> inputs;
  for (const auto& s : specs) {
    auto in = make_input(participant.value(), s);
    if (!in) return in.error();
    inputs.push_back(std::move(in.value()));
  }
  Context c{lines, o.json_lines, !o.openlabel.empty(), classes.value(), {}};
  c.labels.annotator = "evfuse listen";
  c.labels.coordinate_frame = "rgb";
  ListenReport report;
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&t0] { return std::chrono::steady_clock::now() - t0; };
  {
    dds::WaitSet ws;
    std::vector<std::size_t> index;
    for (auto& in : inputs) index.push_back(in->attach(ws));
    auto next_status = std::chrono::seconds(1);
    while (!stop() && (o.duration.count() == 0 || elapsed() < o.duration) &&
           (o.count == 0 || report.received < o.count)) {
      const dds::Ready ready = ws.wait(std::chrono::milliseconds(100));
      for (std::size_t i = 0; i < inputs.size(); ++i) {
        if (ready.has(index[i])) report.received += inputs[i]->take(c);
      }
      if (status != nullptr && elapsed() >= next_status) {
        print_status(*status, inputs, std::chrono::duration<double>(elapsed()).count());
        next_status += std::chrono::seconds(1);
      }
    }
  }
  report.seconds = std::chrono::duration<double>(elapsed()).count();
  for (auto& in : inputs) report.topics.push_back(in->finish(report.seconds));
  report.openlabel_frames = c.labels.frames.size();
  if (!o.openlabel.empty()) {
    if (Status s = io::write_openlabel(o.openlabel, c.labels); !s) return s.error();
  }
  return report;
}

}  // namespace evfuse::playback
