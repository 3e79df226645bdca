#pragma once
/// @file
/// @brief Child processes with captured stdout/stderr, for the benchmark orchestrator and the
/// multi-process integration tests.

#include <sys/types.h>

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "evfuse/core/result.hpp"

namespace evfuse {

/// @brief A running child process. Its stdout and stderr go to files that can be read at any time.
class Subprocess {
 public:
  /// @brief Starts argv[0] (a path) with `argv`; `env` entries are added to the environment.
  ///
  /// The child gets SIGKILL when the thread that started it ends (PR_SET_PDEATHSIG), so a test
  /// or benchmark that crashes leaves no orphaned services behind; start children from a thread
  /// that outlives them (the main thread).
  static Result<Subprocess> start(const std::vector<std::string>& argv,
                                  const std::map<std::string, std::string>& env = {});
  Subprocess(Subprocess&& o) noexcept;
  Subprocess& operator=(Subprocess&& o) noexcept;
  Subprocess(const Subprocess&) = delete;
  Subprocess& operator=(const Subprocess&) = delete;
  /// @brief Kills (SIGKILL) and reaps a child that is still running.
  ~Subprocess();

  pid_t pid() const { return pid_; }
  /// @brief Sends a signal.
  void signal(int sig) const;
  /// @brief Waits for exit; returns the exit code (128+signal when killed), nullopt on timeout.
  std::optional<int> wait(std::chrono::milliseconds timeout);
  /// @brief True while the child runs.
  bool running();
  /// @brief Everything the child wrote to stdout / stderr so far.
  std::string out() const;
  std::string err() const;

 private:
  Subprocess() = default;
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
  std::string out_path_;
  std::string err_path_;
};

/// @brief Absolute path of the running executable (/proc/self/exe).
std::string self_executable();

}  // namespace evfuse
