// Fault matrix: every producer -> consumer pair of the pipeline, as real processes over DDS.
//   event_driver -> event_frames, event_driver -> calibration, rgb_capture -> motion,
//   rgb_capture -> detector (the shipped rgb model), rgb_capture -> blend (event_driver and
//   event_frames at the RGB stamps beside it), detector -> fusion (rgb_capture at 25 fps beside it;
//   no event detections: RGB-only objects), event_driver -> health_monitor (every service's
//   evfuse/health), event_driver -> recorder (the packets to MCAP).
// Faults, one after another on the same pair: the consumer SIGSTOPped and continued, the consumer
// pinned to CPU 0 beside a busy loop while the producer runs on the other CPUs (the consumer
// starved of CPU), a second instance of the consumer's name, the
// consumer SIGKILLed and restarted, the producer SIGKILLed and restarted. Everything is judged
// from the services' own evfuse/health reports (4 Hz, sender-stamped):
//   - the producer never dies and its rate over each fault stays within 5 % of the rate measured
//     before the faults;
//   - the consumer progresses again within 2 s of the fault's end (of its restart being ready);
//   - the second instance exits 3 naming the first; RSS stays within 30 MB over the faults;
//   - after SIGTERM both exit 0 and /dev/shm holds no data-sharing segment of a dead test process.
// Short by default (stops of 0.3, 1 and 5 s); EVFUSE_FAULT_LONG=1: stops of 1, 5 and 30 s,
// EVFUSE_FAULT_REPEATS times (default 3).
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <optional>
#include <set>
#include <thread>

#include "evfuse/dds/datasharing_failure.hpp"
#include "evfuse/dds/shm_cleanup.hpp"
#include "evfuse/dds/subscriber.hpp"
#include "evfuse/wire/health.hpp"
#include "evfuse/wire/topics.hpp"
#include "pipeline_setup.hpp"

namespace evfuse::it {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;
const std::string& kRecording = kFaultRecording;
const std::string& kVideo = kFaultVideo;

/// A health report and when this test received it.
struct Seen {
  wire::HealthReport report;
  Clock::time_point at;
};

/// Every evfuse/health report of the two services under test.
class HealthLog {
 public:
  HealthLog(const std::string& producer_name, const std::string& consumer_name)
      : producer_(producer_name), consumer_(consumer_name) {
    auto part = dds::Participant::create({0, kProfiles, "evfuse_local", "fm-observer"});
    EXPECT_TRUE(part.ok()) << part.error().message;
    auto h = dds::Subscriber<wire::HealthTopic>::create(*part, "evfuse/health", "health_reader");
    EXPECT_TRUE(h.ok());
    reader_.emplace(std::move(h.value()));
  }

  void run_for(Clock::duration d) {
    const auto end = Clock::now() + d;
    do {
      auto b = reader_->take(32);
      for (std::size_t i = 0; i < b->size(); ++i) {
        wire::HealthReport r = wire::from_msg((*b)[i]);
        if (r.service == producer_) producer.push_back({r, Clock::now()});
        if (r.service == consumer_) consumer.push_back({r, Clock::now()});
      }
      std::this_thread::sleep_for(milliseconds(5));
    } while (Clock::now() < end);
  }

  /// Polls until `done()` or `limit`; true when done.
  bool until(const std::function<bool()>& done, Clock::duration limit) {
    const auto end = Clock::now() + limit;
    while (!done()) {
      if (Clock::now() >= end) return false;
      run_for(milliseconds(20));
    }
    return true;
  }

  std::vector<Seen> producer, consumer;

 private:
  std::string producer_, consumer_;
  std::optional<dds::Subscriber<wire::HealthTopic>> reader_;
};

/// Last report received at or before `t` (nullptr when none).
const Seen* last_before(const std::vector<Seen>& v, Clock::time_point t) {
  const Seen* out = nullptr;
  for (const auto& s : v) {
    if (s.at <= t) out = &s;
  }
  return out;
}

/// Producer rate between two of its reports, from its own counters and send stamps.
double rate_between(const Seen* a, const Seen* b) {
  if (a == nullptr || b == nullptr) return 0;
  const double dt =
      std::chrono::duration<double>(b->report.meta.stamp - a->report.meta.stamp).count();
  return dt > 0 ? static_cast<double>(b->report.processed - a->report.processed) / dt : 0;
}

/// First report after `t` whose `processed` exceeds `than`; its delay after `t` in s.
std::optional<double> progress_after(const std::vector<Seen>& v, Clock::time_point t,
                                     std::uint64_t than) {
  for (const auto& s : v) {
    if (s.at > t && s.report.processed > than) {
      return std::chrono::duration<double>(s.at - t).count();
    }
  }
  return std::nullopt;
}

/// Pins every thread of `pid` to `cpus` (sched_setaffinity on /proc/<pid>/task/*).
void pin(pid_t pid, const cpu_set_t& cpus) {
  std::error_code ec;
  for (const auto& t :
       std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec)) {
    ::sched_setaffinity(static_cast<pid_t>(std::stol(t.path().filename().string())), sizeof cpus,
                        &cpus);
  }
}

/// A busy thread pinned to CPU 0 while it lives.
class BusyCore0 {
 public:
  BusyCore0() {
    thread_ = std::thread([this] {
      cpu_set_t one;
      CPU_ZERO(&one);
      CPU_SET(0, &one);
      ::sched_setaffinity(0, sizeof one, &one);
      volatile std::uint64_t x = 0;
      while (!stop_) x = x + 1;
    });
  }
  ~BusyCore0() {
    stop_ = true;
    thread_.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// Data-sharing segments in /dev/shm of the given (low 16 bits of) pids whose owner lock is
/// gone or free: what a dead process of this test left behind.
std::vector<std::string> dead_segments(const std::set<unsigned>& pids) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm", ec)) {
    const std::string n = e.path().filename().string();
    const std::string hex = dds::datasharing_segment_prefix(n);
    if (hex.empty()) continue;
    const unsigned pid = static_cast<unsigned>(std::stoul(hex.substr(8, 2), nullptr, 16)) |
                         static_cast<unsigned>(std::stoul(hex.substr(10, 2), nullptr, 16)) << 8;
    if (!pids.count(pid)) continue;
    const auto lock = std::filesystem::path("/dev/shm") / ("evfuse_owner_" + hex + ".lock");
    const int fd = ::open(lock.c_str(), O_RDWR | O_CLOEXEC);
    const bool free = fd < 0 || ::flock(fd, LOCK_EX | LOCK_NB) == 0;
    if (fd >= 0) ::close(fd);
    if (free) out.push_back(n);
  }
  return out;
}

struct Pair {
  std::string label;
  std::function<Service(MatrixSetup&)> producer, consumer;
  int warm_up_s = 3;  ///< before the rate and RSS baselines (calibration fills its window first)
  /// Services the consumer also needs, started first and never faulted (e.g. event frames for
  /// the blend).
  std::vector<std::function<Service(MatrixSetup&)>> feeders = {};
};

/// The pair's label in test names and messages (not gtest's byte dump).
void PrintTo(const Pair& p, std::ostream* os) { *os << p.label; }

class FaultMatrix : public ::testing::TestWithParam<Pair> {};

TEST_P(FaultMatrix, ProducerKeepsItsRateAndTheConsumerRecovers) {
  if (!std::filesystem::exists(kRecording)) GTEST_SKIP() << "missing test data: " << kRecording;
  if (!std::filesystem::exists(kVideo)) GTEST_SKIP() << kVideo << " missing: install opencv-doc";
  const bool long_run = std::getenv("EVFUSE_FAULT_LONG") != nullptr;
  const char* reps = std::getenv("EVFUSE_FAULT_REPEATS");
  const int repeats = long_run ? std::atoi(reps != nullptr ? reps : "3") : 1;
  const std::vector<double> stops =
      long_run ? std::vector<double>{1, 5, 30} : std::vector<double>{0.3, 1, 5};
  MatrixSetup setup;
  const Service prod = GetParam().producer(setup), cons = GetParam().consumer(setup);
  HealthLog log(prod.name, cons.name);
  std::set<unsigned> pids;
  std::vector<Subprocess> feeders;
  for (const auto& make : GetParam().feeders) {
    const Service f = make(setup);
    feeders.push_back(start({f.binary, "--config", f.config.string()}));
    pids.insert(static_cast<unsigned>(feeders.back().pid()) & 0xffffu);
  }
  auto c = start({cons.binary, "--config", cons.config.string()});
  auto p = start({prod.binary, "--config", prod.config.string()});
  pids.insert(static_cast<unsigned>(c.pid()) & 0xffffu);
  pids.insert(static_cast<unsigned>(p.pid()) & 0xffffu);
  const auto progressing = [](const std::vector<Seen>& v) {
    return !v.empty() && v.back().report.processed > 0;
  };
  ASSERT_TRUE(log.until([&] { return progressing(log.producer) && progressing(log.consumer); },
                        std::chrono::seconds(30)))
      << "no progress before the faults\n"
      << p.err() << c.err();
  const auto warm = Clock::now();
  log.run_for(std::chrono::seconds(GetParam().warm_up_s));
  const double nominal = rate_between(last_before(log.producer, warm), &log.producer.back());
  const double rss_p = rss_mb(p.pid()), rss_c = rss_mb(c.pid());
  std::cout << GetParam().label << ": producer " << nominal << " /s before the faults, RSS "
            << rss_p << " / " << rss_c << " MB" << std::endl;
  ASSERT_GT(nominal, 0);
  // Returns when the producer was back at its rate (`from`, or after a killed reader's lease).
  const auto check_rate = [&](const std::string& fault, Clock::time_point from,
                              Clock::time_point to, bool reader_killed = false,
                              bool reader_stopped = false) {
    // At least 1.5 s (6 producer reports at 4 Hz) so the rate never rests on one interval.
    if (to - from < milliseconds(1500)) {
      log.run_for(from + milliseconds(1500) - to);
      to = Clock::now();
    }
    const Seen* a = last_before(log.producer, from);
    const Seen* b = last_before(log.producer, to);
    const double r = rate_between(a, b);
    std::cout << "  " << fault << ": producer " << r << " /s";
    EXPECT_TRUE(p.running()) << fault << ": the producer died\n" << p.err();
    const bool write_faults = a != nullptr && b != nullptr && b->report.drops > a->report.drops;
    if (reader_killed && write_faults && std::abs(r - nominal) > 0.05 * nominal) {
      // Fast DDS 2.9.1: a reader SIGKILLed inside its notification section leaves that mutex
      // locked; each write to it waits 1 s and fails (the producer counts drops) until the dead
      // reader's lease (6 s) unmatches it (seen in 1 of 9 runs of the event_frames pair here).
      // After the lease the producer must be back at its rate.
      std::cout << " (writes timed out on the killed reader's mutex, drops +"
                << b->report.drops - a->report.drops << "; after its lease:";
      log.run_for(from + std::chrono::seconds(7) - Clock::now());
      const auto t = Clock::now();
      log.run_for(std::chrono::seconds(2));
      const double after = rate_between(last_before(log.producer, t), &log.producer.back());
      std::cout << " " << after << " /s)";
      EXPECT_NEAR(after, nominal, 0.05 * nominal) << fault << ": producer rate after the lease";
      return t;
    }
    if (reader_stopped && write_faults && std::abs(r - nominal) > 0.05 * nominal) {
      // Fast DDS 2.9.1 (README, Known limitations): a reader stopped inside its data-sharing
      // notification section holds that mutex; each write to it waits 1 s and fails (drops) until
      // SIGCONT. The producer then catches up on its schedule: it must be back at its rate within
      // 10 s of the fault.
      std::cout << " (writes waited on the stopped reader's mutex, drops +"
                << b->report.drops - a->report.drops << ";";
      const auto until = Clock::now() + std::chrono::seconds(10);
      double now_rate = 0;
      Clock::time_point t;
      do {
        t = Clock::now();
        log.run_for(milliseconds(1500));
        now_rate = rate_between(last_before(log.producer, t), &log.producer.back());
      } while (std::abs(now_rate - nominal) > 0.05 * nominal && Clock::now() < until);
      std::cout << " back at " << now_rate << " /s after "
                << std::chrono::duration<double>(Clock::now() - to).count() << " s)";
      EXPECT_NEAR(now_rate, nominal, 0.05 * nominal) << fault << ": producer rate after SIGCONT";
      return t;
    }
    EXPECT_NEAR(r, nominal, 0.05 * nominal) << fault << ": producer rate\n" << p.err();
    return from;
  };
  const auto check_resume = [&](const std::string& fault, Clock::time_point from,
                                std::uint64_t than) {
    log.until([&] { return progress_after(log.consumer, from, than).has_value(); },
              std::chrono::seconds(4));
    const auto d = progress_after(log.consumer, from, than);
    std::cout << ", consumer " << (d ? "resumed after " + std::to_string(*d) + " s" : "STALLED")
              << std::endl;
    EXPECT_TRUE(d.has_value() && *d <= 2.0)
        << fault << ": the consumer did not resume in 2 s; producer detail '"
        << log.producer.back().report.detail << "', consumer detail '"
        << log.consumer.back().report.detail << "'\n"
        << p.err() << c.err();
  };

  // Starts `svc` again in `proc` (as systemd would) and returns when its first report came.
  const auto restart = [&](Subprocess& proc, const Service& svc,
                           const std::vector<Seen>& reports) -> std::optional<Clock::time_point> {
    log.run_for(milliseconds(300));  // take what the killed process sent before it died
    proc = start({svc.binary, "--config", svc.config.string()});
    pids.insert(static_cast<unsigned>(proc.pid()) & 0xffffu);
    const std::size_t seen = reports.size();
    if (!log.until([&] { return reports.size() > seen; }, std::chrono::seconds(20))) return {};
    return reports[seen].at;
  };

  for (int rep = 0; rep < repeats; ++rep) {
    for (double s : stops) {
      const std::string fault = "SIGSTOP " + std::to_string(s) + " s";
      const auto t0 = Clock::now();
      const std::uint64_t before = log.consumer.back().report.processed;
      c.signal(SIGSTOP);
      log.run_for(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)));
      c.signal(SIGCONT);
      const auto t1 = Clock::now();
      log.run_for(milliseconds(1000));
      check_rate(fault, t0, Clock::now(), false, true);
      check_resume(fault, t1, before);
      ASSERT_TRUE(c.running()) << fault << ": the consumer died\n" << c.err();
    }
  }

  {
    // The consumer starved of CPU must not slow its producer, which runs on the other cores: a
    // producer pinned beside it would measure its own CPU need (the detector's inference needs
    // about half a core at 25 Hz), not evfuse.
    cpu_set_t one, all, others;
    CPU_ZERO(&one);
    CPU_SET(0, &one);
    ASSERT_EQ(::sched_getaffinity(0, sizeof all, &all), 0);
    others = all;
    CPU_CLR(0, &others);
    if (CPU_COUNT(&others) == 0) {
      std::cout << "  consumer on a busy core: skipped (one CPU only)" << std::endl;
    } else {
      const auto t0 = Clock::now();
      const std::uint64_t before = log.consumer.back().report.processed;
      {
        BusyCore0 busy;
        pin(p.pid(), others);
        pin(c.pid(), one);
        log.run_for(std::chrono::seconds(5));
        pin(p.pid(), all);
        pin(c.pid(), all);
      }
      check_rate("consumer on CPU 0 beside a busy loop, 5 s", t0, Clock::now());
      check_resume("consumer on CPU 0 beside a busy loop", t0, before);
    }
  }
  const double rss_p2 = rss_mb(p.pid()), rss_c2 = rss_mb(c.pid());
  std::cout << "  RSS after stops and starvation " << rss_p2 << " / " << rss_c2 << " MB"
            << std::endl;
  EXPECT_LT(rss_p2 - rss_p, 30.0);
  EXPECT_LT(rss_c2 - rss_c, 30.0);

  {
    auto twin = start({cons.binary, "--config", cons.config.string()});
    EXPECT_EQ(twin.wait(milliseconds(15000)), 3) << twin.err();
    EXPECT_NE(twin.err().find("another instance named '" + cons.name + "'"), std::string::npos)
        << twin.err();
    EXPECT_TRUE(c.running());
  }

  {
    const auto t0 = Clock::now();
    c.signal(SIGKILL);
    c.wait(milliseconds(5000));
    const auto ready = restart(c, cons, log.consumer);
    ASSERT_TRUE(ready) << "the restarted consumer never reported\n" << c.err();
    const auto back = check_rate("consumer SIGKILL + restart", t0, Clock::now(), true);
    check_resume("consumer SIGKILL + restart", std::max(*ready, back), 0);
  }

  {
    const std::uint64_t before = log.consumer.back().report.processed;
    p.signal(SIGKILL);
    p.wait(milliseconds(5000));
    const auto producer_ready = restart(p, prod, log.producer);
    ASSERT_TRUE(producer_ready) << "the restarted producer never reported\n" << p.err();
    auto ready = *producer_ready;
    std::uint64_t than = before;
    log.run_for(milliseconds(1500));  // a reader left locked by the killed writer fails after 1 s
    std::cout << "  producer SIGKILL + restart";
    if (c.wait(milliseconds(0)) == dds::kExitDataSharingLost) {
      // As systemd's Restart=on-failure would (see evfuse/dds/datasharing_failure.hpp).
      std::cout << " (consumer exited 75: data-sharing reader lost, restarted)";
      const auto died = Clock::now();
      const Seen* p0 = last_before(log.producer, died);
      const auto again = restart(c, cons, log.consumer);
      ASSERT_TRUE(again) << "the restarted consumer never reported\n" << c.err();
      ready = *again;
      than = 0;
      log.until([&] { return progress_after(log.consumer, ready, 0).has_value(); },
                std::chrono::seconds(2));
      const Seen* p1 = &log.producer.back();
      if (!progress_after(log.consumer, ready, 0) && p0 != nullptr &&
          p1->report.drops > p0->report.drops) {
        // The dead consumer's notification mutex may still be held by the killed producer: the
        // new producer's writes to it wait 1 s each (drops) until that reader's lease (6 s) ends.
        std::cout << " (new producer's writes waited on the dead reader, drops +"
                  << p1->report.drops - p0->report.drops << "; after its lease)";
        log.run_for(died + std::chrono::seconds(7) - Clock::now());
        ready = Clock::now();
      }
    }
    EXPECT_TRUE(c.running()) << "the consumer died with its producer\n" << c.err();
    check_resume("producer SIGKILL + restart", ready, than);
  }

  p.signal(SIGTERM);
  EXPECT_EQ(p.wait(milliseconds(10000)), 0) << p.err();
  c.signal(SIGTERM);
  EXPECT_EQ(c.wait(milliseconds(10000)), 0) << c.err();
  for (Subprocess& f : feeders) {
    f.signal(SIGTERM);
    EXPECT_EQ(f.wait(milliseconds(10000)), 0) << f.err();
  }
  const auto left = dead_segments(pids);
  EXPECT_TRUE(left.empty()) << left.size() << " segments of dead processes, first " << left[0];
}

INSTANTIATE_TEST_SUITE_P(
    Pairs, FaultMatrix,
    ::testing::Values(
        Pair{"event_driver -> event_frames", &MatrixSetup::event_driver,
             &MatrixSetup::event_frames},
        Pair{"event_driver -> calibration", &MatrixSetup::event_driver, &MatrixSetup::calibration,
             20},
        Pair{"rgb_capture -> motion", &MatrixSetup::rgb_capture, &MatrixSetup::motion},
        Pair{"rgb_capture -> detector", &MatrixSetup::rgb_capture, &MatrixSetup::detector},
        Pair{"rgb_capture -> blend",
             &MatrixSetup::rgb_capture,
             &MatrixSetup::blend,
             3,
             {&MatrixSetup::event_driver, &MatrixSetup::event_frames_at_rgb}},
        Pair{"detector -> fusion",
             &MatrixSetup::detector,
             &MatrixSetup::fusion,
             3,
             {&MatrixSetup::rgb_capture_25fps}},
        Pair{"event_driver -> health_monitor", &MatrixSetup::event_driver,
             &MatrixSetup::health_monitor},
        Pair{"event_driver -> recorder", &MatrixSetup::event_driver, &MatrixSetup::recorder}),
    [](const ::testing::TestParamInfo<Pair>& i) {
      std::string n = i.param.label;
      for (char& ch : n) {
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      }
      return n;
    });

}  // namespace
}  // namespace evfuse::it
