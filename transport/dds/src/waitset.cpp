#include "evfuse/dds/waitset.hpp"

#include <stdexcept>

#include <fastdds/dds/subscriber/InstanceState.hpp>
#include <fastdds/dds/subscriber/SampleState.hpp>
#include <fastdds/dds/subscriber/ViewState.hpp>

namespace evfuse::dds {

namespace fdds = eprosima::fastdds::dds;

WaitSet::WaitSet() { waitset_.attach_condition(guard_); }

WaitSet::~WaitSet() {
  waitset_.detach_condition(guard_);
  for (const Watched& w : watched_) {
    waitset_.detach_condition(*w.condition);
    w.reader->delete_readcondition(w.condition);
  }
}

std::size_t WaitSet::attach_reader(fdds::DataReader* reader) {
  if (watched_.size() >= 64) throw std::runtime_error("dds::WaitSet: more than 64 readers");
  fdds::ReadCondition* c = reader->create_readcondition(
      fdds::ANY_SAMPLE_STATE, fdds::ANY_VIEW_STATE, fdds::ANY_INSTANCE_STATE);
  if (c == nullptr) throw std::runtime_error("dds::WaitSet: cannot create a read condition");
  if (waitset_.attach_condition(*c) != ReturnCode_t::RETCODE_OK) {
    reader->delete_readcondition(c);
    throw std::runtime_error("dds::WaitSet: cannot attach a read condition");
  }
  watched_.push_back({reader, c});
  return watched_.size() - 1;
}

Ready WaitSet::wait(Nanoseconds timeout) {
  const auto s = std::chrono::duration_cast<std::chrono::seconds>(timeout);
  const auto ns = timeout - s;
  fdds::ConditionSeq active;
  waitset_.wait(active, eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(s.count()),
                                                       static_cast<std::uint32_t>(ns.count())));
  Ready r;
  for (const fdds::Condition* c : active) {
    if (c == &guard_) {
      r.woken = true;
      guard_.set_trigger_value(false);
      continue;
    }
    for (std::size_t i = 0; i < watched_.size(); ++i) {
      if (c == watched_[i].condition) r.mask |= std::uint64_t{1} << i;
    }
  }
  return r;
}

void WaitSet::wake() { guard_.set_trigger_value(true); }

}  // namespace evfuse::dds
