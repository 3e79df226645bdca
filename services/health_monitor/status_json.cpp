#include "status_json.hpp"

namespace evfuse::health_monitor {

nlohmann::json to_json(const wire::HealthReport& s) {
  return {{"service", s.service},
          {"state", s.state},
          {"stamp_ns", to_wire_ns(s.meta.stamp)},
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
