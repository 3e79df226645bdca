#include "evfuse/dds/bench.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <set>
#include <thread>

#include "evfuse/core/checksum.hpp"
#include "evfuse/core/stats.hpp"
#include "evfuse/core/subprocess.hpp"
#include "evfuse/core/time.hpp"
#include "evfuse/dds/publisher.hpp"
#include "evfuse/dds/shm_cleanup.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/msg/EventPacketPubSubTypes.h"
#include "evfuse/msg/ImagePubSubTypes.h"

namespace evfuse::dds::bench {

namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;
constexpr std::uint32_t kWidth = 1920, kHeight = 1200;

struct Profiles {
  std::string participant, writer, reader;
};

Profiles profiles_for(const WorkerOptions& o) {
  if (o.transport == "zero_copy") {
    return o.stream == "frames" ? Profiles{"evfuse_local", "sensor_writer", "sensor_reader"}
                                : Profiles{"evfuse_local", "events_writer", "events_reader"};
  }
  return o.stream == "frames"
             ? Profiles{"evfuse_udp_loopback", "bench_udp_writer", "bench_udp_reader"}
             : Profiles{"evfuse_udp_loopback", "bench_udp_events_writer",
                        "bench_udp_events_reader"};
}

std::uint64_t pattern_word(std::uint64_t seq, std::uint64_t i) {
  return (seq + 1) * 0x9E3779B97F4A7C15ULL + i * 0xD6E8FEB86659FD93ULL;
}

void fill(msg::Image& img, std::uint64_t seq) {
  img.width(kWidth);
  img.height(kHeight);
  img.step(kWidth * 3);
  img.encoding(EVFUSE_ENCODING_BGR8);
  img.data_size(kWidth * kHeight * 3);
  std::uint8_t* d = img.data().data();
  for (std::uint64_t i = 0; i < img.data_size() / 8; ++i) {
    const std::uint64_t w = pattern_word(seq, i);
    std::memcpy(d + 8 * i, &w, 8);
  }
  img.checksum(checksum64({d, img.data_size()}));
}

bool verify(const msg::Image& img) {
  return img.data_size() <= EVFUSE_IMAGE_MAX_BYTES &&
         checksum64({img.data().data(), img.data_size()}) == img.checksum();
}

void fill(msg::EventPacket& p, std::uint64_t seq) {
  p.count(EVFUSE_EVENT_PACKET_CAPACITY);
  p.width(640);
  p.height(480);
  p.t_begin_us(static_cast<std::int64_t>(seq) * 1000);
  p.t_end_us(static_cast<std::int64_t>(seq + 1) * 1000);
  auto& ev = p.events();
  for (std::uint32_t i = 0; i < EVFUSE_EVENT_PACKET_CAPACITY; ++i) {
    const std::uint64_t w = pattern_word(seq, i);
    ev[i].t_us(p.t_begin_us() + (i >> 6));
    ev[i].x(static_cast<std::uint16_t>(w % 640));
    ev[i].y(static_cast<std::uint16_t>((w >> 16) % 480));
    ev[i].polarity(static_cast<std::uint8_t>((w >> 40) & 1));
  }
}

bool verify(const msg::EventPacket& p) {
  const std::uint64_t seq = p.header().seq();
  if (p.count() != EVFUSE_EVENT_PACKET_CAPACITY) return false;
  const auto& ev = p.events();
  for (std::uint32_t i = 0; i < p.count(); ++i) {
    const std::uint64_t w = pattern_word(seq, i);
    if (ev[i].x() != w % 640 || ev[i].y() != (w >> 16) % 480 ||
        ev[i].polarity() != ((w >> 40) & 1) ||
        ev[i].t_us() != static_cast<std::int64_t>(seq) * 1000 + (i >> 6)) {
      return false;
    }
  }
  return true;
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

template <class PubSub>
int publish(const WorkerOptions& o, std::shared_ptr<Participant> participant, const Profiles& pr) {
  auto pub = Publisher<PubSub>::create(participant, o.topic, pr.writer);
  if (!pub) {
    std::cerr << pub.error().message << "\n";
    return 2;
  }
  const auto t_match = Clock::now();
  while (pub->matched() == 0 && seconds_since(t_match) < o.match_timeout_s) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (pub->matched() == 0) {
    std::cerr << "no subscriber matched on " << o.topic << "\n";
    return 3;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o.rate_hz));
  const auto t0 = Clock::now();
  std::vector<int> per_second;
  int published = 0;
  for (int seq = 0; seq < o.count; ++seq) {
    std::this_thread::sleep_until(t0 + seq * period);
    auto loan = pub->loan();
    if (!loan) continue;
    (*loan)->header().seq(static_cast<std::uint64_t>(seq));
    fill(**loan, static_cast<std::uint64_t>(seq));
    (*loan)->header().stamp_ns(to_wire_ns(CommonClock::now()));
    if (pub->publish(std::move(*loan))) {
      ++published;
      const auto w = static_cast<std::size_t>(seconds_since(t0));
      if (per_second.size() <= w) per_second.resize(w + 1, 0);
      ++per_second[w];
    }
  }
  const double elapsed = seconds_since(t0);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  json out = {{"role", "pub"},
              {"published", published},
              {"elapsed_s", elapsed},
              {"rate_hz", published / elapsed},
              {"loan_failures", pub->loan_failures()},
              {"write_failures", pub->write_failures()},
              {"per_second", per_second}};
  std::cout << out.dump() << std::endl;
  return 0;
}

template <class PubSub>
int subscribe(const WorkerOptions& o, std::shared_ptr<Participant> participant,
              const Profiles& pr) {
  auto sub = Subscriber<PubSub>::create(participant, o.topic, pr.reader);
  if (!sub) {
    std::cerr << sub.error().message << "\n";
    return 2;
  }
  std::vector<double> latency_ms;
  std::set<std::uint64_t> seqs;
  std::uint64_t ok = 0, corrupted = 0;
  const auto t_start = Clock::now();
  Clock::time_point first{}, last{};
  bool got_any = false;
  while (static_cast<int>(seqs.size()) < o.count) {
    const double idle = got_any ? std::chrono::duration<double>(Clock::now() - last).count()
                                : seconds_since(t_start);
    if (idle > (got_any ? o.idle_timeout_s : o.match_timeout_s + 1)) break;
    if (!sub->wait(std::chrono::milliseconds(100))) continue;
    auto batch = sub->take(8);
    for (std::size_t i = 0; i < batch->size(); ++i) {
      const auto recv = CommonClock::now();
      const auto& s = (*batch)[i];
      const double lat = static_cast<double>(to_wire_ns(recv) - s.header().stamp_ns()) / 1e6;
      const std::uint64_t seq = s.header().seq();
      const bool content_ok = verify(s);
      if (!batch->still_valid(i)) continue;
      last = Clock::now();
      if (!got_any) first = last;
      got_any = true;
      seqs.insert(seq);
      if (content_ok) {
        ++ok;
        latency_ms.push_back(lat);
      } else {
        ++corrupted;
      }
    }
  }
  const auto st = sub->stats();
  const double span = std::chrono::duration<double>(last - first).count();
  json out = {{"role", "sub"},
              {"received", seqs.size()},
              {"checksum_ok", ok},
              {"corrupted", corrupted},
              {"overwritten", st.overwritten},
              {"lost", st.lost},
              {"rate_hz", span > 0 ? static_cast<double>(seqs.size() - 1) / span : 0.0},
              {"latency_median_ms", quantile(latency_ms, 0.5)},
              {"latency_p99_ms", quantile(latency_ms, 0.99)},
              {"latency_max_ms", quantile(latency_ms, 1.0)}};
  std::cout << out.dump() << std::endl;
  return 0;
}

}  // namespace

int run_worker(const WorkerOptions& o) {
  clean_stale_shared_memory();
  const Profiles pr = profiles_for(o);
  auto participant = Participant::create(
      {o.domain, o.profiles, pr.participant, "evfuse-bench-" + o.role + "-" + o.transport});
  if (!participant) {
    std::cerr << participant.error().message << "\n";
    return 2;
  }
  const bool frames = o.stream == "frames";
  if (o.role == "pub") {
    return frames ? publish<msg::ImagePubSubType>(o, *participant, pr)
                  : publish<msg::EventPacketPubSubType>(o, *participant, pr);
  }
  return frames ? subscribe<msg::ImagePubSubType>(o, *participant, pr)
                : subscribe<msg::EventPacketPubSubType>(o, *participant, pr);
}

namespace {

Result<json> run_case(const BenchOptions& b, const std::string& stream,
                      const std::string& transport, int count, double rate) {
  const std::string topic =
      "evfuse/bench/" + std::to_string(getpid()) + "/" + stream + "/" + transport;
  auto args = [&](const std::string& role) {
    return std::vector<std::string>{b.executable,
                                    "bench",
                                    "dds-worker",
                                    "--role",
                                    role,
                                    "--transport",
                                    transport,
                                    "--stream",
                                    stream,
                                    "--topic",
                                    topic,
                                    "--profiles",
                                    b.profiles.string(),
                                    "--domain",
                                    std::to_string(b.domain),
                                    "--count",
                                    std::to_string(count),
                                    "--rate",
                                    std::to_string(rate)};
  };
  auto sub = Subprocess::start(args("sub"));
  if (!sub) return sub.error();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  auto pub = Subprocess::start(args("pub"));
  if (!pub) return pub.error();
  const auto limit = std::chrono::milliseconds(static_cast<int>(1000.0 * count / rate) + 40000);
  const auto pub_rc = pub->wait(limit);
  const auto sub_rc = sub->wait(std::chrono::milliseconds(20000));
  if (!pub_rc || *pub_rc != 0 || !sub_rc || *sub_rc != 0) {
    return Error{stream + "/" + transport +
                 " worker failed: pub=" + (pub_rc ? std::to_string(*pub_rc) : "timeout") + " sub=" +
                 (sub_rc ? std::to_string(*sub_rc) : "timeout") + " " + pub->err() + sub->err()};
  }
  try {
    return json{{"publisher", json::parse(pub->out())}, {"subscriber", json::parse(sub->out())}};
  } catch (const json::exception& e) {
    return Error{stream + "/" + transport + ": unreadable worker output: " + e.what()};
  }
}

}  // namespace

Result<json> run(const BenchOptions& b, const std::function<void(const std::string&)>& progress) {
  json report;
  std::uint64_t corrupted = 0;
  struct Stream {
    std::string name;
    int count;
    double rate;
    std::size_t bytes;
  };
  const Stream streams[] = {{"frames", b.frames, b.frame_rate_hz, sizeof(msg::Image)},
                            {"events", b.packets, b.packet_rate_hz, sizeof(msg::EventPacket)}};
  for (const auto& s : streams) {
    if (s.count <= 0) continue;
    json entry = {{"sample_bytes", s.bytes}, {"rate_hz", s.rate}, {"count", s.count}};
    for (const std::string transport : {"zero_copy", "udp"}) {
      progress(s.name + " over " + transport + ": " + std::to_string(s.count) + " samples at " +
               std::to_string(static_cast<int>(s.rate)) + " Hz");
      auto r = run_case(b, s.name, transport, s.count, s.rate);
      if (!r) return r.error();
      entry[transport] = r.value()["subscriber"];
      entry[transport]["published"] = r.value()["publisher"]["published"];
      entry[transport]["publish_rate_hz"] = r.value()["publisher"]["rate_hz"];
      corrupted += r.value()["subscriber"]["corrupted"].get<std::uint64_t>();
    }
    const double zc = entry["zero_copy"]["latency_median_ms"];
    const double zc99 = entry["zero_copy"]["latency_p99_ms"];
    entry["udp_over_zero_copy_median"] =
        zc > 0 ? entry["udp"]["latency_median_ms"].get<double>() / zc : 0.0;
    entry["udp_over_zero_copy_p99"] =
        zc99 > 0 ? entry["udp"]["latency_p99_ms"].get<double>() / zc99 : 0.0;
    report[s.name] = entry;
  }
  report["corrupted_total"] = corrupted;
  report["copy_free_check"] =
      "subscriber reads every delivered sample in place and verifies the publisher's checksum "
      "(frames) or the full event pattern (events)";
  return report;
}

}  // namespace evfuse::dds::bench
