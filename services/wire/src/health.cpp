#include "evfuse/wire/health.hpp"

namespace evfuse::wire {

void to_msg(const HealthReport& r, msg::ServiceHealth& out) {
  to_msg(r.meta, out.header());
  out.service(r.service.substr(0, 64));
  out.state(r.state.substr(0, 16));
  out.period_s(r.period_s);
  out.rate_hz(r.rate_hz);
  out.latency_p50_ms(r.latency_p50_ms);
  out.latency_p99_ms(r.latency_p99_ms);
  out.processed(r.processed);
  out.drops(r.drops);
  out.errors(r.errors);
  out.overwritten(r.overwritten);
  out.detail(r.detail.substr(0, 255));
}

HealthReport from_msg(const msg::ServiceHealth& m) {
  HealthReport r;
  r.meta = from_msg(m.header());
  r.service = m.service().to_string();
  r.state = m.state().to_string();
  r.period_s = m.period_s();
  r.rate_hz = m.rate_hz();
  r.latency_p50_ms = m.latency_p50_ms();
  r.latency_p99_ms = m.latency_p99_ms();
  r.processed = m.processed();
  r.drops = m.drops();
  r.errors = m.errors();
  r.overwritten = m.overwritten();
  r.detail = m.detail().to_string();
  return r;
}

}  // namespace evfuse::wire
