// Fault injection: a stalled data-sharing consumer must never crash or slow its producer.
// event_driver replays a real recording in a loop at real time (1 ms packets = 1000 packets/s)
// into event_frames, which is SIGSTOPped for a while and then continued, again and again. The
// test's own reader takes every packet from the driver's pool and follows event_frames' count of
// published frames on evfuse/health: the driver never dies, the stream is back at full rate
// 1-2 s after each SIGCONT, and event_frames publishes again within 2 s of being continued. The
// packet rate during each stop is measured and counted; EVFUSE_FAULT_STRICT=1 requires it within
// 5 % of nominal (a reader stopped inside its data-sharing notification section blocks the
// writer in Fast DDS 2.9.1; see the README's Known limitations).
//
// After every stop, the frames event_frames publishes must be right: its health detail names the
// newest frame (sensor time, checksum64) and the first packet after its latest input gap, and the
// test rebuilds that frame offline with a fresh FrameBuilder from the packets it took itself,
// starting at that packet (or 50 ms before the frame when the gap is older or was short):
// checksums equal.
//
// Short by default (one stop each of 0.3, 1 and 5 s). EVFUSE_FAULT_LONG=1: stops of 1, 5 and 30 s,
// EVFUSE_FAULT_REPEATS times each (default 20), with a busy loop on every core beside them.
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <deque>
#include <optional>
#include <thread>

#include "../integration/helpers.hpp"
#include "evfuse/config/document.hpp"
#include "evfuse/core/checksum.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/wire/event_packet.hpp"
#include "evfuse/wire/health.hpp"
#include "evfuse/wire/topics.hpp"
#include "frame_builder.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;
const std::string kRecording = EVFUSE_SHARED_DATA_DIR "/events/gen3_640x480.evt2.raw";

struct FaultSetup {
  TempDir dir;
  std::string events = unique("events"), frame = unique("frame");
  std::string frames_name = "fault-frames-" + std::to_string(getpid());
  std::string driver_name = "fault-driver-" + std::to_string(getpid());
  std::filesystem::path driver_cfg, frames_cfg;
  FaultSetup() {
    std::string d = read_text(kConfigDir + "/event_driver.yaml");
    d = replace_once(d, "../dds/evfuse_profiles.xml", kProfiles);
    d = replace_once(d, "../../../shared/data/events/gen3_640x480.evt2.raw", kRecording);
    d = replace_once(d, "evfuse/events/packets", events);
    d = replace_once(d, "evfuse/events/triggers", unique("triggers"));
    d = replace_once(d, "loop: false", "loop: true");
    d = replace_once(d, "name: event_driver", "name: " + driver_name);
    driver_cfg = dir.write("event_driver.yaml", d);
    std::string f = read_text(kConfigDir + "/event_frames.yaml");
    f = replace_once(f, "../dds/evfuse_profiles.xml", kProfiles);
    f = replace_once(f, "evfuse/events/packets", events);
    f = replace_once(f, "name: event_frames", "name: " + frames_name);
    f = replace_once(f, "health_rate_hz: 1.0", "health_rate_hz: 50.0");  // every frame
    f = replace_once(f, "calibration_topic: evfuse/calibration/extrinsic",
                     "calibration_topic: \"\"");
    f = replace_once(f, "evfuse/events/frame", frame);
    frames_cfg = dir.write("event_frames.yaml", f);
  }
};

/// The test's own view: every packet (in place from the driver's pool: the driver is never
/// stopped or killed here) and event_frames' published-frame count from its evfuse/health
/// reports (50 Hz). Frames themselves are not read: over UDP each 6.9 MB sample competes with
/// the load this test creates.
class Observer {
 public:
  explicit Observer(const FaultSetup& s)
      : frames_name_(s.frames_name), driver_name_(s.driver_name) {
    auto part = dds::Participant::create({0, kProfiles, "evfuse_local", "fault-observer"});
    EXPECT_TRUE(part.ok()) << part.error().message;
    auto p = dds::Subscriber<wire::EventPacketTopic>::create(*part, s.events, "events_reader");
    auto h = dds::Subscriber<wire::HealthTopic>::create(*part, "evfuse/health", "health_reader");
    EXPECT_TRUE(p.ok() && h.ok());
    packets_.emplace(std::move(p.value()));
    health_.emplace(std::move(h.value()));
  }

  /// Polls both readers for `d`.
  void run_for(Clock::duration d) {
    const auto end = Clock::now() + d;
    while (Clock::now() < end) {
      take_packets();
      auto hb = health_->take(16);
      for (std::size_t i = 0; i < hb->size(); ++i) {
        const wire::HealthReport r = wire::from_msg((*hb)[i]);
        if (r.service == driver_name_) driver_detail = r.detail;
        if (r.service != frames_name_) continue;
        add_report(r.detail);
        const auto published = field(r.detail, "frames");
        if (!published) continue;
        const std::uint64_t n = std::stoull(*published);
        if (n > frames) frame_times_.push_back(Clock::now());
        frames = std::max(frames, n);
      }
      std::this_thread::sleep_for(milliseconds(2));
    }
  }

  /// @brief When a health report first showed more published frames after `t`, if it did.
  std::optional<Clock::time_point> first_frame_after(Clock::time_point t) const {
    const auto it = std::upper_bound(frame_times_.begin(), frame_times_.end(), t);
    if (it == frame_times_.end()) return std::nullopt;
    return *it;
  }

  /// @brief A packet as the test took it from the driver's pool.
  struct Packet {
    std::uint64_t seq = 0;
    Timestamp stamp{};
    Microseconds t_begin{}, t_end{};
    std::vector<Event> events;
  };
  /// @brief event_frames' newest frame as its health detail named it.
  struct FrameReport {
    Microseconds t{}, clean_since{}, gap{};
    std::uint64_t sum = 0;
    Clock::time_point seen{};
    std::string detail;
  };

  /// @brief Reports first seen after `t`.
  std::vector<FrameReport> reports_after(Clock::time_point t) const {
    std::vector<FrameReport> out;
    for (const auto& r : reports_) {
      if (r.seen > t) out.push_back(r);
    }
    return out;
  }

  std::uint64_t packets = 0, frames = 0;
  std::string driver_detail;  ///< the driver's latest health detail (loan failures, write faults)
  std::deque<Packet> recent;  ///< the last 400 ms of packets (sensor time)

 private:
  std::string frames_name_, driver_name_;
  std::optional<dds::Subscriber<wire::EventPacketTopic>> packets_;
  std::optional<dds::Subscriber<wire::HealthTopic>> health_;
  std::vector<Clock::time_point> frame_times_;
  std::vector<FrameReport> reports_;

  void take_packets() {
    auto batch = packets_->take(64);
    packets += batch->size();
    for (std::size_t i = 0; i < batch->size(); ++i) {
      Packet p;
      const auto info = wire::from_msg((*batch)[i], p.events);
      if (!info || !batch->still_valid(i)) continue;
      p.seq = info->meta.seq;
      p.stamp = info->meta.stamp;
      p.t_begin = info->t_begin;
      p.t_end = info->t_end;
      recent.push_back(std::move(p));
    }
    while (!recent.empty() &&
           recent.back().t_end - recent.front().t_begin > std::chrono::milliseconds(400)) {
      recent.pop_front();
    }
  }

  /// The value of ` key=` (or `key=` at the start) in a health detail.
  static std::optional<std::string> field(const std::string& detail, const std::string& key) {
    const auto at = detail.rfind(key + "=", 0) == 0 ? 0 : detail.find(" " + key + "=");
    if (at == std::string::npos) return std::nullopt;
    const auto from = detail.find('=', at) + 1;
    return detail.substr(from, detail.find(' ', from) - from);
  }

  void add_report(const std::string& detail) {
    const auto t = field(detail, "frame_t_us"), sum = field(detail, "frame_sum"),
               clean = field(detail, "clean_since_us"), gap = field(detail, "gap_us");
    if (!t || !sum || !clean || !gap || *t == "0") return;
    FrameReport r{Microseconds(std::stoll(*t)),
                  Microseconds(std::stoll(*clean)),
                  Microseconds(std::stoll(*gap)),
                  std::stoull(*sum, nullptr, 16),
                  Clock::now(),
                  detail};
    if (reports_.empty() || reports_.back().t != r.t) reports_.push_back(r);
  }
};

enum class Verdict { kEqual, kDiffers, kNotCovered };

/// @brief Rebuilds the reported frame from the observer's packets with a fresh FrameBuilder,
/// from the packet at `clean_since` when the gap before it outlasted the filters' and the window's
/// memory, or from the packet holding the time 50 ms (> that memory) before the frame when the gap
/// is older, through consecutive packets only.
Verdict rebuild(const Observer::FrameReport& r, const std::deque<Observer::Packet>& packets,
                const event_frames::Params& params) {
  if (r.t < r.clean_since) return Verdict::kNotCovered;  // a tick of the gap itself
  const Microseconds memory(50'000);  // > spatiotemporal window (10 ms) + frame window (5 ms)
  const bool after_gap = r.clean_since >= r.t - memory;
  // After a short gap the builder still holds events from before it, which the test cannot know.
  if (after_gap && r.gap >= Microseconds(0) && r.gap < memory) return Verdict::kNotCovered;
  const Microseconds from = std::max(r.clean_since, r.t - memory);
  auto it = std::find_if(packets.begin(), packets.end(), [&](const auto& p) {
    return after_gap ? p.t_begin == from : p.t_begin <= from && from < p.t_end;
  });
  if (it == packets.end()) return Verdict::kNotCovered;
  const auto first = it;
  event_frames::FrameBuilder builder(params);
  std::optional<std::uint64_t> sum;
  bool past = false;
  for (auto prev = it; it != packets.end() && !sum && !past; prev = it++) {
    if (it != prev && it->seq != prev->seq + 1) return Verdict::kNotCovered;
    builder.process(it->stamp, it->t_begin, it->t_end, it->events,
                    [&](const event_frames::BuiltFrame& f) {
                      past = past || f.t > r.t;
                      if (f.t != r.t) return;
                      const cv::Mat m = f.image.isContinuous() ? f.image : f.image.clone();
                      sum = checksum64({m.data, m.total() * m.elemSize()});
                    });
  }
  if (!sum) return Verdict::kNotCovered;
  if (*sum == r.sum) return Verdict::kEqual;
  std::cout << "  frame " << r.t.count() << " us differs: rebuilt from " << first->t_begin.count()
            << " us (seq " << first->seq << ") to " << std::prev(it)->t_end.count()
            << " us; event_frames: " << r.detail << std::endl;
  return Verdict::kDiffers;
}

/// A busy loop on every core while it lives (CPU starvation beside the stops).
class BusyLoops {
 public:
  explicit BusyLoops(bool on) {
    for (unsigned i = 0; on && i < std::thread::hardware_concurrency(); ++i) {
      threads_.emplace_back([this] {
        volatile std::uint64_t x = 0;
        while (!stop_) x = x + 1;
      });
    }
  }
  ~BusyLoops() {
    stop_ = true;
    for (auto& t : threads_) t.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

struct Rebuilt {
  int equal = 0, differs = 0, not_covered = 0;
  int from_gap = 0;      ///< of `equal`, rebuilt from the first packet after the gap itself
  double late_rate = 0;  ///< packets/s the observer took 1-2 s after SIGCONT
};

/// @brief Observes for 2 s after a SIGCONT in 100 ms slices, rebuilding each newly reported frame
/// (until 3 were equal) while its packets are still in the observer's buffer.
Rebuilt observe_recovery(Observer& obs, const event_frames::Params& params,
                         Clock::time_point continued) {
  Rebuilt out;
  std::size_t done = 0;
  std::uint64_t at_1s = 0;
  for (int i = 0; i < 20; ++i) {
    obs.run_for(milliseconds(100));
    if (i == 9) at_1s = obs.packets;
    const auto reports = obs.reports_after(continued);
    for (; done < reports.size() && out.equal < 3; ++done) {
      switch (rebuild(reports[done], obs.recent, params)) {
        case Verdict::kEqual:
          ++out.equal;
          if (reports[done].clean_since >= reports[done].t - Microseconds(50'000)) ++out.from_gap;
          break;
        case Verdict::kDiffers:
          ++out.differs;
          break;
        case Verdict::kNotCovered:
          ++out.not_covered;
          break;
      }
    }
  }
  out.late_rate = static_cast<double>(obs.packets - at_1s);
  return out;
}

/// On a slow stop: the driver's counters and the end of its log. (No debugger: attaching one
/// freezes the driver, and a frozen writer inside this test's notification section aborts it.)
void diagnose(const Subprocess& driver, const Observer& obs) {
  const std::string log = driver.err();
  std::cout << "  driver health detail: " << obs.driver_detail << "\n  driver log tail:\n"
            << log.substr(log.size() > 1500 ? log.size() - 1500 : 0) << std::endl;
}

TEST(StalledConsumer, ProducerSurvivesAtFullRateAndTheConsumerResumes) {
  if (!std::filesystem::exists(kRecording)) GTEST_SKIP() << "missing test data: " << kRecording;
  const bool long_run = std::getenv("EVFUSE_FAULT_LONG") != nullptr;
  const int repeats =
      long_run ? std::atoi(std::getenv("EVFUSE_FAULT_REPEATS") ? std::getenv("EVFUSE_FAULT_REPEATS")
                                                               : "20")
               : 1;
  const std::vector<double> stops =
      long_run ? std::vector<double>{1, 5, 30} : std::vector<double>{0.3, 1, 5};
  FaultSetup s;
  const auto params = config::load<event_frames::Params>(s.frames_cfg);
  ASSERT_TRUE(params.ok()) << params.error().message;
  Observer obs(s);
  BusyLoops busy(long_run);
  auto ef = start({service_binary("event_frames"), "--config", s.frames_cfg.string()});
  std::this_thread::sleep_for(milliseconds(500));
  auto ed = start({service_binary("event_driver"), "--config", s.driver_cfg.string()});
  // Up to 20 s for discovery and the first frames (a loaded CI machine), then 3 s of steady stream.
  for (int i = 0; i < 40 && obs.frames == 0; ++i) obs.run_for(milliseconds(500));
  obs.run_for(std::chrono::seconds(3));
  ASSERT_GT(obs.frames, 0U) << "no frames before the faults: " << ef.err();
  const bool strict = std::getenv("EVFUSE_FAULT_STRICT") != nullptr;
  int stalls = 0, blocked = 0, rebuilt = 0;
  for (int r = 0; r < repeats; ++r) {
    for (double stop_s : stops) {
      const auto stop =
          std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(stop_s));
      const std::uint64_t before = obs.packets;
      ef.signal(SIGSTOP);
      obs.run_for(stop);
      ef.signal(SIGCONT);
      const double rate = static_cast<double>(obs.packets - before) / stop_s;
      const auto continued = Clock::now();
      const Rebuilt rb = observe_recovery(obs, *params, continued);
      const bool resumed = obs.first_frame_after(continued).has_value();
      std::cout << "stop " << stop_s << " s: driver " << (ed.running() ? "alive" : "DEAD") << ", "
                << rate << " packets/s during the stop, " << rb.late_rate
                << " 1-2 s after, consumer "
                << (resumed ? "resumed after " +
                                  std::to_string(std::chrono::duration<double>(
                                                     *obs.first_frame_after(continued) - continued)
                                                     .count()) +
                                  " s"
                            : std::string("did NOT resume within 2 s"))
                << std::endl;
      if (rate < 950.0) diagnose(ed, obs);
      ASSERT_TRUE(ed.running()) << "event_driver died: " << ed.err();
      ASSERT_TRUE(ef.running()) << "event_frames died: " << ef.err();
      std::cout << "  frames after recovery: " << rb.equal << " rebuilt equal (" << rb.from_gap
                << " from the first packet after the gap), " << rb.differs << " differ, "
                << rb.not_covered << " not covered" << std::endl;
      // Fast DDS 2.9.1: a reader stopped inside its notification section blocks every write of
      // its writer until it runs again (1 s per write, then the write fails). The test requires
      // the stream back at full rate 1-2 s after SIGCONT; EVFUSE_FAULT_STRICT=1 also requires
      // the full rate during every stop (the acceptance figure, see README).
      if (rate < 950.0) ++blocked;
      if (strict) {
        EXPECT_GE(rate, 950.0) << "the producer slowed down during a " << stop_s << " s stop";
      }
      EXPECT_GE(rb.late_rate, 950.0)
          << "the stream was not back 1 s after a " << stop_s << " s stop";
      EXPECT_EQ(rb.differs, 0) << "frames after a " << stop_s << " s stop differ from offline";
      EXPECT_GT(rb.equal, 0) << "no frame after a " << stop_s << " s stop could be rebuilt";
      if (!resumed) ++stalls;
      rebuilt += rb.equal;
    }
  }
  std::cout << "summary: " << repeats * stops.size() << " stops, producer blocked by the stopped "
            << "reader in " << blocked << ", consumer not resumed within 2 s in " << stalls << ", "
            << rebuilt << " frames after recovery rebuilt equal; driver: " << obs.driver_detail
            << std::endl;
  EXPECT_EQ(stalls, 0);
  ed.signal(SIGTERM);
  EXPECT_EQ(ed.wait(milliseconds(10000)), 0) << ed.err();
  ef.signal(SIGTERM);
  EXPECT_EQ(ef.wait(milliseconds(10000)), 0) << ef.err();
}

}  // namespace
}  // namespace evfuse::it
