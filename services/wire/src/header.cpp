#include "evfuse/wire/header.hpp"

namespace evfuse::wire {

void to_msg(const Meta& meta, msg::SampleHeader& out) {
  out.stamp_ns(to_wire_ns(meta.stamp));
  out.seq(meta.seq);
  out.sensor_id(meta.sensor_id);
  out.reserved(0);
}

Meta from_msg(const msg::SampleHeader& header) {
  return {from_wire_ns(header.stamp_ns()), header.seq(), header.sensor_id()};
}

}  // namespace evfuse::wire
