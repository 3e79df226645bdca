#pragma once
/// @file
/// @brief Graceful stop on SIGINT/SIGTERM. Construct first thing in main(), before any thread
/// exists: it blocks the signals process-wide and receives them on its own thread (sigwait).
/// SIGUSR1 does not stop: it counts a "user request" (e.g. calibrate now) that services poll.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <list>
#include <mutex>
#include <thread>

#include "evfuse/core/time.hpp"

namespace evfuse::service {

/// @brief Becomes "requested" when SIGINT or SIGTERM arrives or request() is called.
class StopSignal {
 public:
  StopSignal();
  ~StopSignal();
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  /// @brief True once a stop was requested.
  bool requested() const { return requested_.load(); }
  /// @brief Sleeps up to `timeout`; returns true as soon as a stop is requested.
  bool wait_for(Nanoseconds timeout);
  /// @brief Requests a stop (as a signal would).
  void request(int signal_number = 0);
  /// @brief The signal that caused the stop, 0 if none.
  int signal_number() const { return signal_.load(); }
  /// @brief Counts a user request (as SIGUSR1 does); never stops.
  void request_user() {
    user_requests_.fetch_add(1);
    notify_listeners();
  }
  /// @brief User requests (SIGUSR1 or request_user()) received so far.
  std::uint64_t user_requests() const { return user_requests_.load(); }

  /// @brief Keeps a wake-up callback registered while it lives (e.g. waking a dds::WaitSet).
  class Listener {
   public:
    Listener(Listener&& o) noexcept : owner_(o.owner_), it_(o.it_) { o.owner_ = nullptr; }
    Listener(const Listener&) = delete;
    Listener& operator=(const Listener&) = delete;
    Listener& operator=(Listener&&) = delete;
    ~Listener();

   private:
    friend class StopSignal;
    Listener(StopSignal* owner, std::list<std::function<void()>>::iterator it)
        : owner_(owner), it_(it) {}
    StopSignal* owner_;
    std::list<std::function<void()>>::iterator it_;
  };
  /// @brief Calls `wake` (from the signal thread) on every stop or user request while the
  /// returned Listener lives.
  Listener add_listener(std::function<void()> wake);

 private:
  std::atomic<bool> requested_{false};
  std::atomic<int> signal_{0};
  std::atomic<std::uint64_t> user_requests_{0};
  std::mutex mutex_;
  std::condition_variable cv_;
  std::mutex listeners_mutex_;
  std::list<std::function<void()>> listeners_;
  std::thread waiter_;

  void notify_listeners();
};

}  // namespace evfuse::service
