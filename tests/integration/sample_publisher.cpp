// A DDS peer for the recording tests: publishes `--count` deterministic samples of every evfuse
// type on topics under `--prefix`, at `--rate` Hz, after a reader matched each topic, and writes
// what it published (per topic: count, first/last field values in the dotted paths that
// tests/mcap_check/check.mjs reads) to `--expect`.
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "evfuse/dds/participant.hpp"
#include "evfuse/dds/publisher.hpp"
#include "evfuse/dds/shm_cleanup.hpp"
#include "evfuse/wire/topics.hpp"

namespace {

using namespace evfuse;
using json = nlohmann::json;

struct Options {
  std::string prefix, profiles, expect;
  int count = 10;
  double rate = 20;
  double wait_s = 15;
};

void header(msg::SampleHeader& h, std::uint64_t stamp_ns, std::uint64_t seq) {
  h.stamp_ns(stamp_ns);
  h.seq(seq);
  h.sensor_id(7);
  h.reserved(0);
}

std::uint64_t fill(msg::Image& m, int i) {
  m.width(64);
  m.height(48);
  m.step(64 * 3);
  m.encoding(1);
  m.data_size(64 * 48 * 3);
  m.checksum(0);
  m.sensor_t_us(0);
  m.source_frame_id(static_cast<std::uint32_t>(i + 1));
  std::uint64_t sum = 0;
  for (std::uint32_t k = 0; k < m.data_size(); ++k) {
    m.data()[k] = static_cast<std::uint8_t>((k * 7 + static_cast<std::uint32_t>(i)) & 255U);
    sum += m.data()[k];
  }
  return sum;
}

void fill(msg::EventPacket& m, int i) {
  m.t_begin_us(i * 1000);
  m.t_end_us(i * 1000 + 1000);
  m.width(640);
  m.height(480);
  m.count(100);
  m.dropped(0);
  for (int k = 0; k < 100; ++k) {
    auto& e = m.events()[static_cast<std::size_t>(k)];
    e.t_us(i * 1000 + k * 10);
    e.x(static_cast<std::uint16_t>((i * 7 + k) % 640));
    e.y(static_cast<std::uint16_t>(k % 480));
    e.polarity(static_cast<std::uint8_t>(k & 1));
    e.reserved({0, 0, 0});
  }
}

void fill(msg::TriggerPacket& m, int i) {
  m.count(2);
  m.reserved(0);
  for (int k = 0; k < 2; ++k) {
    auto& e = m.edges()[static_cast<std::size_t>(k)];
    e.t_us(i * 1000 + k * 500);
    e.channel(0);
    e.value(static_cast<std::uint8_t>(k == 0));
    e.reserved({0, 0, 0, 0, 0, 0});
  }
}

void fill(msg::DetectionList& m, int i) {
  m.source(1);
  m.count(3);
  for (int k = 0; k < 3; ++k) {
    auto& d = m.detections()[static_cast<std::size_t>(k)];
    d.x(10.0f * static_cast<float>(k + i));
    d.y(20.0f);
    d.width(30.0f);
    d.height(15.0f);
    d.score(0.5f);
    d.class_id(static_cast<std::uint32_t>(k));
  }
}

void fill(msg::FusedObjectList& m, int i) {
  m.count(2);
  m.reserved(0);
  for (int k = 0; k < 2; ++k) {
    auto& o = m.objects()[static_cast<std::size_t>(k)];
    o.track_id(static_cast<std::uint64_t>(i * 2 + k + 1));
    o.class_id(static_cast<std::uint32_t>(k));
    o.score(0.75f);
    o.x(100.0f + static_cast<float>(i));
    o.y(50.0f);
    o.width(40.0f);
    o.height(20.0f);
    o.vx(2.5f);
    o.vy(-1.0f);
    o.sources(3);
    o.age(static_cast<std::uint32_t>(i));
  }
}

void fill(msg::ExtrinsicCalibration& m, int i) {
  m.transform({1.0, 0.0, static_cast<double>(i), 0.0, 1.0, 2.0, 0.0, 0.0, 1.0});
  m.reprojection_error_px(0.25);
  m.status(2);
  m.inliers(100);
  m.event_width(640);
  m.event_height(480);
  m.rgb_width(1920);
  m.rgb_height(1200);
}

void fill(msg::ServiceHealth& m, int i) {
  m.service("sample_publisher");
  m.state("running");
  m.period_s(1.0);
  m.rate_hz(20.0);
  m.latency_p50_ms(1.5);
  m.latency_p99_ms(3.0);
  m.processed(static_cast<std::uint64_t>(i));
  m.drops(0);
  m.errors(0);
  m.overwritten(0);
  m.detail("i=" + std::to_string(i));
}

/// @brief One topic: a publisher and the expected values.
struct AnyTopic {
  virtual ~AnyTopic() = default;
  virtual int matched() const = 0;
  virtual bool publish(int i, std::uint64_t stamp_ns, json& first, json& last) = 0;
  std::string name;
};

template <class T>
struct Topic final : AnyTopic {
  explicit Topic(evfuse::dds::Publisher<T> p) : pub(std::move(p)) {}
  int matched() const override { return pub.matched(); }
  bool publish(int i, std::uint64_t stamp_ns, json& first, json& last) override {
    using Msg = typename T::type;
    json values;
    auto one = [&](Msg& m) {
      header(m.header(), stamp_ns, static_cast<std::uint64_t>(i));
      values["header.seq"] = std::to_string(i);
      values["header.stamp_ns"] = std::to_string(stamp_ns);
      if constexpr (std::is_same_v<Msg, msg::Image>) {
        values["data.sum"] = std::to_string(fill(m, i));
        values["width"] = "64";
        values["data_size"] = "9216";
      } else {
        fill(m, i);
      }
      if constexpr (std::is_same_v<Msg, msg::EventPacket>) {
        values["count"] = "100";
        values["events.head.1.x"] = std::to_string((i * 7 + 1) % 640);
      }
      if constexpr (std::is_same_v<Msg, msg::FusedObjectList>) {
        values["objects.head.1.track_id"] = std::to_string(i * 2 + 2);
      }
      if constexpr (std::is_same_v<Msg, msg::ServiceHealth>) {
        values["detail"] = "i=" + std::to_string(i);
      }
      if constexpr (std::is_same_v<Msg, msg::ExtrinsicCalibration>) {
        values["transform.head.2"] = std::to_string(i);
      }
    };
    bool ok = false;
    if constexpr (std::is_same_v<Msg, msg::ServiceHealth>) {
      Msg m;
      one(m);
      ok = pub.write(m);
    } else {
      auto loan = pub.loan();
      if (!loan) return false;
      one(**loan);
      ok = pub.publish(std::move(*loan));
    }
    if (i == 0) first = values;
    last = values;
    return ok;
  }
  evfuse::dds::Publisher<T> pub;
};

template <class T>
std::unique_ptr<AnyTopic> make(const std::shared_ptr<evfuse::dds::Participant>& p,
                               const std::string& name, const std::string& profile) {
  auto pub = evfuse::dds::Publisher<T>::create(p, name, profile);
  if (!pub) {
    std::cerr << pub.error().message << "\n";
    std::exit(3);
  }
  auto t = std::make_unique<Topic<T>>(std::move(pub.value()));
  t->name = name;
  return t;
}

int run(const Options& o) {
  evfuse::dds::clean_stale_shared_memory();
  auto p = evfuse::dds::Participant::create({0, o.profiles, "evfuse_local", "sample_publisher"});
  if (!p) {
    std::cerr << p.error().message << "\n";
    return 3;
  }
  std::vector<std::unique_ptr<AnyTopic>> topics;
  topics.push_back(make<wire::ImageTopic>(*p, o.prefix + "/rgb/image", "sensor_writer"));
  topics.push_back(make<wire::EventPacketTopic>(*p, o.prefix + "/events/packets", "events_writer"));
  topics.push_back(
      make<wire::TriggerPacketTopic>(*p, o.prefix + "/events/triggers", "triggers_writer"));
  topics.push_back(
      make<wire::DetectionsTopic>(*p, o.prefix + "/detections/rgb", "detections_writer"));
  topics.push_back(
      make<wire::FusedObjectsTopic>(*p, o.prefix + "/fusion/objects", "objects_writer"));
  topics.push_back(
      make<wire::ExtrinsicTopic>(*p, o.prefix + "/calibration/extrinsic", "calibration_writer"));
  topics.push_back(make<wire::HealthTopic>(*p, o.prefix + "/health", "health_writer"));
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.wait_s);
  for (const auto& t : topics) {
    while (t->matched() == 0 && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // reliable readers settle
  json expect = {{"channels", json::object()}};
  std::vector<json> first(topics.size()), last(topics.size());
  std::vector<int> failed(topics.size(), 0);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < o.count; ++i) {
    std::this_thread::sleep_until(t0 + std::chrono::duration<double>(i / o.rate));
    const auto stamp = static_cast<std::uint64_t>(CommonClock::now().time_since_epoch().count());
    for (std::size_t k = 0; k < topics.size(); ++k) {
      if (!topics[k]->publish(i, stamp, first[k], last[k])) ++failed[k];
    }
  }
  for (std::size_t k = 0; k < topics.size(); ++k) {
    expect["channels"][topics[k]->name] = {
        {"messages", o.count - failed[k]}, {"first", first[k]}, {"last", last[k]}};
  }
  std::ofstream(o.expect) << expect.dump(2) << "\n";
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // readers take the last ones
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Publishes deterministic samples of every evfuse type (recording tests)"};
  Options o;
  app.add_option("--prefix", o.prefix)->required();
  app.add_option("--profiles", o.profiles)->required();
  app.add_option("--expect", o.expect)->required();
  app.add_option("--count", o.count);
  app.add_option("--rate", o.rate);
  app.add_option("--wait", o.wait_s);
  CLI11_PARSE(app, argc, argv);
  return run(o);
}
