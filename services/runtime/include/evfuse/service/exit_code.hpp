#pragma once
/// @file
/// @brief The exit codes every service uses (systemd units and tests rely on them).

namespace evfuse::service {

/// @brief Process exit codes.
enum ExitCode : int {
  kExitOk = 0,            ///< stopped as asked, or the input ended
  kExitUsage = 2,         ///< bad command line (CLI11's message on stderr)
  kExitConfig = 2,        ///< the YAML file is invalid: one line names file, line and key
  kExitStartup = 3,       ///< a resource could not be opened at start (profiles, topic, source)
  kExitSourceFailed = 4,  ///< the input failed while running (e.g. an unreadable recording)
  kExitOutputFailed = 5,  ///< the output failed while running (e.g. a full disk)
  kExitDataSharingLost =
      75,  ///< a Fast DDS data-sharing reader was lost (dds::kExitDataSharingLost)
};

}  // namespace evfuse::service
