#include "conversion.hpp"

namespace evfuse::health_monitor {

ServiceStatus from_msg(const msg::ServiceHealth& m) {
  ServiceStatus s;
  s.service = m.service().to_string();
  s.state = m.state().to_string();
  s.stamp = from_wire_ns(m.header().stamp_ns());
  s.rate_hz = m.rate_hz();
  s.latency_p50_ms = m.latency_p50_ms();
  s.latency_p99_ms = m.latency_p99_ms();
  s.processed = m.processed();
  s.drops = m.drops();
  s.errors = m.errors();
  s.overwritten = m.overwritten();
  s.detail = m.detail().to_string();
  return s;
}

nlohmann::json to_json(const ServiceStatus& s) {
  return {{"service", s.service},
          {"state", s.state},
          {"stamp_ns", to_wire_ns(s.stamp)},
          {"rate_hz", s.rate_hz},
          {"latency_p50_ms", s.latency_p50_ms},
          {"latency_p99_ms", s.latency_p99_ms},
          {"processed", s.processed},
          {"drops", s.drops},
          {"errors", s.errors},
          {"overwritten", s.overwritten},
          {"detail", s.detail}};
}

}  // namespace evfuse::health_monitor
