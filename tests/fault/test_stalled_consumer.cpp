// Fault injection: a stalled data-sharing consumer must never crash or slow its producer.
// event_driver replays a real recording in a loop at real time (1 ms packets = 1000 packets/s)
// into event_frames, which is SIGSTOPped for a while and then continued, again and again. The
// test's own reader takes every packet from the driver's pool and follows event_frames' count of
// published frames on evfuse/health: the driver never dies, its packet rate during each stop
// stays within 5 % of nominal, and event_frames publishes again within 2 s of being continued.
//
// Short by default (one stop each of 0.3, 1 and 5 s). EVFUSE_FAULT_LONG=1: stops of 1, 5 and 30 s,
// EVFUSE_FAULT_REPEATS times each (default 20), with a busy loop on every core beside them.
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <optional>
#include <thread>

#include "../integration/helpers.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/wire/event_packet.hpp"
#include "evfuse/wire/health.hpp"
#include "evfuse/wire/topics.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;
const std::string kRecording = EVFUSE_SHARED_DATA_DIR "/events/gen3_640x480.evt2.raw";

struct FaultSetup {
  TempDir dir;
  std::string events = unique("events"), frame = unique("frame");
  std::string frames_name = "fault-frames-" + std::to_string(getpid());
  std::filesystem::path driver_cfg, frames_cfg;
  FaultSetup() {
    std::string d = read_text(kConfigDir + "/event_driver.yaml");
    d = replace_once(d, "../dds/evfuse_profiles.xml", kProfiles);
    d = replace_once(d, "../../../shared/data/events/gen3_640x480.evt2.raw", kRecording);
    d = replace_once(d, "evfuse/events/packets", events);
    d = replace_once(d, "evfuse/events/triggers", unique("triggers"));
    d = replace_once(d, "loop: false", "loop: true");
    driver_cfg = dir.write("event_driver.yaml", d);
    std::string f = read_text(kConfigDir + "/event_frames.yaml");
    f = replace_once(f, "../dds/evfuse_profiles.xml", kProfiles);
    f = replace_once(f, "evfuse/events/packets", events);
    f = replace_once(f, "name: event_frames", "name: " + frames_name);
    f = replace_once(f, "health_rate_hz: 1.0", "health_rate_hz: 10.0");
    f = replace_once(f, "calibration_topic: evfuse/calibration/extrinsic",
                     "calibration_topic: \"\"");
    f = replace_once(f, "evfuse/events/frame", frame);
    frames_cfg = dir.write("event_frames.yaml", f);
  }
};

/// The test's own view: every packet (in place from the driver's pool: the driver is never
/// stopped or killed here) and event_frames' published-frame count from its evfuse/health
/// reports (10 Hz). Frames themselves are not read: over UDP each 6.9 MB sample competes with
/// the load this test creates.
class Observer {
 public:
  explicit Observer(const FaultSetup& s) : frames_name_(s.frames_name) {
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
      packets += packets_->take(64)->size();
      auto hb = health_->take(16);
      for (std::size_t i = 0; i < hb->size(); ++i) {
        const wire::HealthReport r = wire::from_msg((*hb)[i]);
        if (r.service != frames_name_) continue;
        const auto at = r.detail.find("frames=");
        if (at == std::string::npos) continue;
        const std::uint64_t n = std::stoull(r.detail.substr(at + 7));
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

  std::uint64_t packets = 0, frames = 0;

 private:
  std::string frames_name_;
  std::optional<dds::Subscriber<wire::EventPacketTopic>> packets_;
  std::optional<dds::Subscriber<wire::HealthTopic>> health_;
  std::vector<Clock::time_point> frame_times_;
};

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
  Observer obs(s);
  BusyLoops busy(long_run);
  auto ef = start({service_binary("event_frames"), "--config", s.frames_cfg.string()});
  std::this_thread::sleep_for(milliseconds(500));
  auto ed = start({service_binary("event_driver"), "--config", s.driver_cfg.string()});
  // Up to 20 s for discovery and the first frames (a loaded CI machine), then 3 s of steady stream.
  for (int i = 0; i < 40 && obs.frames == 0; ++i) obs.run_for(milliseconds(500));
  obs.run_for(std::chrono::seconds(3));
  ASSERT_GT(obs.frames, 0U) << "no frames before the faults: " << ef.err();
  int stalls = 0;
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
      obs.run_for(std::chrono::seconds(2));
      const bool resumed = obs.first_frame_after(continued).has_value();
      std::cout << "stop " << stop_s << " s: driver " << (ed.running() ? "alive" : "DEAD") << ", "
                << rate << " packets/s during the stop, consumer "
                << (resumed ? "resumed after " +
                                  std::to_string(std::chrono::duration<double>(
                                                     *obs.first_frame_after(continued) - continued)
                                                     .count()) +
                                  " s"
                            : std::string("did NOT resume within 2 s"))
                << std::endl;
      ASSERT_TRUE(ed.running()) << "event_driver died: " << ed.err();
      ASSERT_TRUE(ef.running()) << "event_frames died: " << ef.err();
      EXPECT_GE(rate, 950.0) << "the producer slowed down during a " << stop_s << " s stop";
      if (!resumed) ++stalls;
    }
  }
  EXPECT_EQ(stalls, 0);
  ed.signal(SIGTERM);
  EXPECT_EQ(ed.wait(milliseconds(10000)), 0) << ed.err();
  ef.signal(SIGTERM);
  EXPECT_EQ(ef.wait(milliseconds(10000)), 0) << ef.err();
}

}  // namespace
}  // namespace evfuse::it
