#include "health_msg.hpp"

namespace evfuse::service {

msg::ServiceHealth to_msg(const HealthSnapshot& s, const std::string& service,
                          const std::string& state, std::uint64_t seq) {
  msg::ServiceHealth m;
  m.header().stamp_ns(to_wire_ns(CommonClock::now()));
  m.header().seq(seq);
  m.service(service.substr(0, 64));
  m.state(state.substr(0, 16));
  m.period_s(s.period_s);
  m.rate_hz(s.rate_hz);
  m.latency_p50_ms(s.latency_p50_ms);
  m.latency_p99_ms(s.latency_p99_ms);
  m.processed(s.processed);
  m.drops(s.drops);
  m.errors(s.errors);
  m.overwritten(s.overwritten);
  m.detail(s.detail.substr(0, 255));
  return m;
}

}  // namespace evfuse::service
