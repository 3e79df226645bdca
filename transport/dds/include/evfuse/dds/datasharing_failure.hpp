#pragma once
/// @file
/// @brief A process-wide handler for the one Fast DDS 2.9.1 failure evfuse cannot recover from
/// inside the process: a data-sharing reader's listener thread throws
/// boost::interprocess::interprocess_exception ("Interprocess mutex timeout when locking") when
/// its shared notification mutex stays locked for 1 s, typically because the writer process was
/// SIGKILLed while holding it. The mutex is not robust, so that reader can never be notified
/// again (later Fast DDS versions catch the exception, but the reader stays deaf as well).

#include <string>

namespace evfuse::dds {

/// @brief Exit code of a process that lost a data-sharing reader this way (EX_TEMPFAIL):
/// systemd's Restart=on-failure starts it again, with fresh shared-memory segments.
inline constexpr int kExitDataSharingLost = 75;

/// @brief Installs a std::terminate handler: an uncaught exception whose what() names the
/// interprocess lock timeout prints one line "<time> <label> [critical] ..." to stderr and ends
/// the process with kExitDataSharingLost (no core dump, owner locks released by the kernel);
/// any other uncaught exception goes to the previous handler (abort). Idempotent.
void install_datasharing_failure_handler(const std::string& label);

/// @brief True when `what` is the message of the Fast DDS interprocess lock timeout.
bool is_interprocess_lock_timeout(const std::string& what);

}  // namespace evfuse::dds
