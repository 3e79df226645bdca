#include "application.hpp"

#include <fstream>
#include <map>

#include "evfuse/dds/subscriber.hpp"
#include "evfuse/service/runtime.hpp"
#include "evfuse/wire/health.hpp"
#include "evfuse/wire/topics.hpp"
#include "params.hpp"
#include "status_json.hpp"

namespace evfuse::health_monitor {

namespace {

struct Entry {
  wire::HealthReport status;
  std::chrono::steady_clock::time_point seen;
  bool stale = false;
};

class Monitor {
 public:
  Monitor(const Params& p, service::Runtime& rt) : p_(p), rt_(rt) {}

  int run() {
    auto sub = dds::Subscriber<wire::HealthTopic>::create(rt_.participant(), "evfuse/health",
                                                          "health_reader");
    if (!sub) {
      rt_.log().error("{}", sub.error().message);
      return service::kExitStartup;
    }
    if (!p_.monitor.json_lines.empty()) {
      out_.open(p_.monitor.json_lines, std::ios::app);
      if (!out_) {
        rt_.log().error("{}: cannot open for appending", p_.monitor.json_lines.string());
        return service::kExitStartup;
      }
    }
    rt_.ready();
    auto next_report = std::chrono::steady_clock::now() + p_.monitor.report_period;
    while (!rt_.stop_requested()) {
      rt_.heartbeat();
      if (sub->wait(std::chrono::milliseconds(100))) consume(*sub->take());
      if (std::chrono::steady_clock::now() >= next_report) {
        next_report += p_.monitor.report_period;
        report();
      }
    }
    report();
    return service::kExitOk;
  }

 private:
  template <class Batch>
  void consume(Batch& batch) {
    for (std::size_t i = 0; i < batch.size(); ++i) {
      wire::HealthReport s = wire::from_msg(batch[i]);
      rt_.health().add_processed();
      rt_.health().record_latency(CommonClock::now() - s.meta.stamp);
      if (out_.is_open()) append(s);
      auto& e = services_[s.service];
      if (e.stale) rt_.log().info("{} is back", s.service);
      e = {std::move(s), std::chrono::steady_clock::now(), false};
    }
  }

  // A line that could not be written (full disk, the file gone bad) is counted as an error and
  // logged every 100 failures; the stream is reset and the next line tried again.
  void append(const wire::HealthReport& s) {
    out_ << to_json(s).dump() << '\n' << std::flush;
    if (out_) return;
    out_.clear();
    rt_.health().add_errors(1);
    if (write_errors_++ % 100 == 0) {
      rt_.log().error("{}: cannot append a health line ({} lost so far)",
                      p_.monitor.json_lines.string(), write_errors_);
    }
  }

  void report() {
    const auto now = std::chrono::steady_clock::now();
    for (auto& [name, e] : services_) {
      const bool stale = now - e.seen > p_.monitor.stale_after;
      if (stale && !e.stale) rt_.log().warn("{} is stale (no health sample)", name);
      e.stale = stale;
      rt_.log().info("{:<24} {:<9} {:8.1f} Hz  p50 {:7.2f} ms  drops {}  errors {}  overwritten {}",
                     name, stale ? "STALE" : e.status.state, e.status.rate_hz,
                     e.status.latency_p50_ms, e.status.drops, e.status.errors,
                     e.status.overwritten);
    }
  }

  const Params& p_;
  service::Runtime& rt_;
  std::map<std::string, Entry> services_;
  std::ofstream out_;
  std::uint64_t write_errors_ = 0;
};

}  // namespace

int run(const service::ServiceArgs& args, service::StopSignal& stop) {
  return service::run<Params>(
      args, stop, [](const Params& p, service::Runtime& rt) { return Monitor(p, rt).run(); });
}

}  // namespace evfuse::health_monitor
