#include "evfuse/dds/datasharing_failure.hpp"

#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <exception>
#include <mutex>

namespace evfuse::dds {

namespace {

std::array<char, 128> g_label{};
std::terminate_handler g_previous = nullptr;

std::string current_what() {
  const std::exception_ptr e = std::current_exception();
  if (!e) return {};
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& ex) {
    return ex.what();
  } catch (...) {
  }
  return {};
}

[[noreturn]] void on_terminate() {
  const std::string what = current_what();
  if (is_interprocess_lock_timeout(what)) {
    const auto now = std::chrono::system_clock::now();
    const std::time_t t = std::chrono::system_clock::to_time_t(now);
    std::tm tm{};
    ::localtime_r(&t, &tm);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M:%S", &tm);
    std::fprintf(stderr,
                 "%s %s [critical] Fast DDS data-sharing lock timed out (%s): a peer process died "
                 "or stalled holding a shared-memory mutex and Fast DDS 2.9.1 cannot recover this "
                 "reader; exiting %d for a restart\n",
                 stamp, g_label.data(), what.c_str(), kExitDataSharingLost);
    std::fflush(stderr);
    ::_exit(kExitDataSharingLost);
  }
  if (g_previous != nullptr) g_previous();
  std::abort();
}

}  // namespace

bool is_interprocess_lock_timeout(const std::string& what) {
  return what.find("Interprocess mutex timeout when locking") != std::string::npos;
}

void install_datasharing_failure_handler(const std::string& label) {
  static std::once_flag once;
  std::snprintf(g_label.data(), g_label.size(), "%s", label.c_str());
  std::call_once(once, [] { g_previous = std::set_terminate(&on_terminate); });
}

}  // namespace evfuse::dds
