#include "evfuse/core/thread_priority.hpp"

#include <pthread.h>
#include <sched.h>

#include <cstring>

namespace evfuse {

ScopedRealtime::ScopedRealtime(int priority) {
  if (priority <= 0) return;
  sched_param old{};
  if (const int e = ::pthread_getschedparam(::pthread_self(), &old_policy_, &old); e != 0) {
    error_ = std::strerror(e);
    return;
  }
  old_priority_ = old.sched_priority;
  sched_param p{};
  p.sched_priority = priority;
  if (const int e = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &p); e != 0) {
    error_ = "SCHED_FIFO priority " + std::to_string(priority) + ": " + std::strerror(e) +
             " (needs CAP_SYS_NICE or LimitRTPRIO)";
    return;
  }
  active_ = true;
}

ScopedRealtime::~ScopedRealtime() {
  if (!active_) return;
  sched_param p{};
  p.sched_priority = old_priority_;
  ::pthread_setschedparam(::pthread_self(), old_policy_, &p);
}

void use_normal_scheduling() {
  int policy = 0;
  sched_param p{};
  if (::pthread_getschedparam(::pthread_self(), &policy, &p) != 0 || policy == SCHED_OTHER) return;
  p.sched_priority = 0;
  ::pthread_setschedparam(::pthread_self(), SCHED_OTHER, &p);
}

}  // namespace evfuse
