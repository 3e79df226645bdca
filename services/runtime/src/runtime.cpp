#include "evfuse/service/runtime.hpp"

#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <spdlog/sinks/stdout_color_sinks.h>

#include "evfuse/core/thread_priority.hpp"
#include "evfuse/dds/datasharing_failure.hpp"
#include "evfuse/dds/publisher.hpp"
#include "evfuse/dds/shm_cleanup.hpp"
#include "evfuse/wire/health.hpp"
#include "evfuse/wire/topics.hpp"

namespace evfuse::service {

struct Runtime::HealthWriter {
  dds::Publisher<wire::HealthTopic> pub;
  std::uint64_t seq = 0;
  wire::HealthTopic::type sample;
};

namespace {
constexpr const char* kHealthTopic = "evfuse/health";

std::int64_t steady_ns() {
  return std::chrono::duration_cast<Nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

Nanoseconds watchdog_period() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0 && usec > 0) {
    return std::chrono::microseconds(static_cast<std::int64_t>(usec));
  }
  return Nanoseconds::zero();
}
}  // namespace

dds::ProfileNeeds endpoint_profiles() {
  dds::ProfileNeeds n;
  for (const char* family : {"sensor", "events", "triggers", "calibration", "health"}) {
    n.writers.push_back(std::string(family) + "_writer");
    n.readers.push_back(std::string(family) + "_reader");
  }
  return n;
}

Runtime::Runtime(StopSignal& stop, config::ServiceSection service, const ServiceArgs& args)
    : stop_(stop), service_(std::move(service)) {
  if (args.run_for_s > 0) deadline_ = CommonClock::now() + seconds_to_ns(args.run_for_s);
  logger_ = spdlog::stderr_color_mt(service_.name + "-" + std::to_string(getpid()));
  logger_->set_pattern("%Y-%m-%d %H:%M:%S.%e " + service_.name + " [%l] %v");
  logger_->set_level(
      spdlog::level::from_str(args.log_level.empty() ? service_.log_level : args.log_level));
  last_heartbeat_ns_ = steady_ns();
}

Result<std::unique_ptr<Runtime>> Runtime::create(const config::ServiceSection& service,
                                                 const config::DdsSection& dds_cfg,
                                                 const ServiceArgs& args, StopSignal& stop) {
  std::unique_ptr<Runtime> rt(new Runtime(stop, service, args));
  dds::install_datasharing_failure_handler(service.name);
  auto instance = InstanceLock::acquire(dds_cfg.domain_id, service.name);
  if (!instance) return instance.error();
  rt->instance_.emplace(std::move(instance.value()));
  for (const auto& f : dds::clean_stale_shared_memory()) {
    rt->log().warn("removed stale shared-memory file {}", f);
  }
  rt->realtime_priority_ = dds_cfg.realtime_priority;
  auto participant = [&] {
    const ScopedRealtime realtime(dds_cfg.realtime_priority);  // its threads inherit the policy
    if (!realtime.error().empty()) {
      rt->log().warn("dds.realtime_priority: {}; DDS threads on normal scheduling",
                     realtime.error());
      rt->realtime_priority_ = 0;
    }
    return dds::Participant::create(
        {dds_cfg.domain_id, dds_cfg.profiles_file, dds_cfg.participant_profile, service.name});
  }();
  if (!participant) return participant.error();
  rt->participant_ = participant.value();
  auto pub =
      dds::Publisher<wire::HealthTopic>::create(rt->participant_, kHealthTopic, "health_writer");
  if (!pub) return pub.error();
  rt->health_writer_.reset(new HealthWriter{std::move(pub.value()), 0, {}});
  rt->housekeeping_ = std::thread([r = rt.get()] { r->housekeeping(); });
  rt->log().info("started: domain {}, profile '{}' from {}", dds_cfg.domain_id,
                 dds_cfg.participant_profile, dds_cfg.profiles_file.string());
  return rt;
}

Runtime::~Runtime() {
  sd_notify(0, "STOPPING=1");
  closing_ = true;
  stop_.request();
  if (housekeeping_.joinable()) housekeeping_.join();
  if (health_writer_) {
    publish_health("stopping");
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // let the last sample go out
  }
  health_writer_.reset();
  participant_.reset();
  spdlog::drop(logger_->name());
}

void Runtime::ready() {
  ready_ = true;
  heartbeat();
  sd_notify(0, "READY=1\nSTATUS=running");
  log().info("ready");
}

void Runtime::heartbeat() { last_heartbeat_ns_.store(steady_ns(), std::memory_order_relaxed); }

bool Runtime::stop_requested() const {
  if (stop_.requested()) return true;
  if (deadline_.time_since_epoch().count() != 0 && CommonClock::now() >= deadline_) {
    stop_.request();
    return true;
  }
  return false;
}

bool Runtime::wait_for_stop(Nanoseconds d) {
  if (deadline_.time_since_epoch().count() != 0) {
    d = std::min(d, std::max(Nanoseconds::zero(), deadline_ - CommonClock::now()));
  }
  stop_.wait_for(d);
  return stop_requested();
}

dds::Ready Runtime::wait(dds::WaitSet& ws, Nanoseconds timeout) {
  if (deadline_.time_since_epoch().count() != 0) {
    timeout = std::min(timeout, std::max(Nanoseconds::zero(), deadline_ - CommonClock::now()));
  }
  if (stop_requested()) return {};
  return ws.wait(timeout);
}

StopSignal::Listener Runtime::watch(dds::WaitSet& ws) {
  return stop_.add_listener([&ws] { ws.wake(); });
}

void Runtime::publish_health(const char* fixed_state) {
  const HealthSnapshot s = health_.snapshot(service_.health_period);
  const char* state = fixed_state != nullptr ? fixed_state
                      : !ready_              ? "starting"
                      : s.degraded           ? "degraded"
                                             : "running";
  wire::HealthReport r{{CommonClock::now(), health_writer_->seq++, 0},
                       service_.name,
                       state,
                       s.period_s,
                       s.rate_hz,
                       s.latency_p50_ms,
                       s.latency_p99_ms,
                       s.processed,
                       s.drops,
                       s.errors,
                       s.overwritten,
                       s.detail};
  wire::to_msg(r, health_writer_->sample);
  health_writer_->pub.write(health_writer_->sample);
  if (s.degraded) {
    log().warn("degraded: drops {}, errors {}, overwritten {}", s.drops, s.errors, s.overwritten);
  }
}

void Runtime::housekeeping() {
  const Nanoseconds wd = watchdog_period();
  const Nanoseconds tick =
      wd.count() > 0 ? std::min(service_.health_period, wd / 2) : service_.health_period;
  auto next_health = std::chrono::steady_clock::now() + service_.health_period;
  while (!closing_ && !stop_.wait_for(tick)) {
    if (wd.count() > 0 && steady_ns() - last_heartbeat_ns_.load() < wd.count()) {
      sd_notify(0, "WATCHDOG=1");
    }
    if (std::chrono::steady_clock::now() >= next_health) {
      next_health += service_.health_period;
      dds::harden_shared_memory();  // pools of writers created since
      publish_health(nullptr);
    }
  }
}

}  // namespace evfuse::service
