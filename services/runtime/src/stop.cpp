#include "evfuse/service/stop.hpp"

#include <pthread.h>
#include <signal.h>

namespace evfuse::service {

namespace {
sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGUSR1);  // user request, counted
  sigaddset(&set, SIGUSR2);  // internal: wakes the waiter on destruction
  return set;
}
}  // namespace

StopSignal::StopSignal() {
  sigset_t set = stop_signals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  waiter_ = std::thread([this, set] {
    for (;;) {
      int sig = 0;
      if (sigwait(&set, &sig) != 0) continue;
      if (sig == SIGUSR2) return;
      if (sig == SIGUSR1) {
        request_user();
        continue;
      }
      request(sig);
    }
  });
}

StopSignal::~StopSignal() {
  requested_ = true;
  pthread_kill(waiter_.native_handle(), SIGUSR2);
  waiter_.join();
}

bool StopSignal::wait_for(Nanoseconds timeout) {
  std::unique_lock lock(mutex_);
  return cv_.wait_for(lock, timeout, [this] { return requested(); });
}

void StopSignal::request(int signal_number) {
  {
    std::lock_guard lock(mutex_);
    if (!requested_.exchange(true)) signal_ = signal_number;
  }
  cv_.notify_all();
  notify_listeners();
}

StopSignal::Listener StopSignal::add_listener(std::function<void()> wake) {
  std::lock_guard lock(listeners_mutex_);
  return Listener(this, listeners_.insert(listeners_.end(), std::move(wake)));
}

StopSignal::Listener::~Listener() {
  if (owner_ == nullptr) return;
  std::lock_guard lock(owner_->listeners_mutex_);
  owner_->listeners_.erase(it_);
}

void StopSignal::notify_listeners() {
  std::lock_guard lock(listeners_mutex_);
  for (const auto& wake : listeners_) wake();
}

}  // namespace evfuse::service
