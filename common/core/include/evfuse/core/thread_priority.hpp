#pragma once
/// @file
/// @brief Real-time scheduling for the few threads whose wake-up time is the product (a replay's
/// dispatcher, the DDS threads that stamp received samples), and a way back for the others.

#include <string>

namespace evfuse {

/// @brief Runs the calling thread at SCHED_FIFO `priority` (1..99) until destroyed, then restores
/// its previous policy. Threads started meanwhile inherit SCHED_FIFO (Linux default), which is how
/// a library's internal threads (Fast DDS receive and listener threads) get it. Priority 0 does
/// nothing. Needs CAP_SYS_NICE or an RLIMIT_RTPRIO at least `priority` (systemd: LimitRTPRIO=);
/// when refused, nothing changes and error() says why.
class ScopedRealtime {
 public:
  explicit ScopedRealtime(int priority);
  ~ScopedRealtime();
  ScopedRealtime(const ScopedRealtime&) = delete;
  ScopedRealtime& operator=(const ScopedRealtime&) = delete;

  /// @brief True when the thread now runs at SCHED_FIFO.
  bool active() const { return active_; }
  /// @brief Why SCHED_FIFO was refused; empty when active or not asked for.
  const std::string& error() const { return error_; }

 private:
  bool active_ = false;
  int old_policy_ = 0;
  int old_priority_ = 0;
  std::string error_;
};

/// @brief Puts the calling thread on the normal time-sharing policy (SCHED_OTHER): for bulk work
/// (compression, file reads, decoding ahead) in a thread a real-time thread may have started.
void use_normal_scheduling();

}  // namespace evfuse
