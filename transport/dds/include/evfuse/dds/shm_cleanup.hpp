#pragma once
/// @file
/// @brief Removes Fast DDS data-sharing segments left in /dev/shm by processes that died
/// (SIGKILL, crash). `fastdds shm clean` does not remove them.

#include <filesystem>
#include <string>
#include <vector>

namespace evfuse::dds {

/// @brief Deletes every `fast_datasharing_*` file in `dir` whose creating process no longer
/// runs. Returns the paths removed.
std::vector<std::string> clean_stale_datasharing_segments(
    const std::filesystem::path& dir = "/dev/shm");

/// @brief Deletes zombie Fast DDS shared-memory transport files in `dir` (segments
/// `fastrtps_<id>` and ports `fastrtps_portN`): those whose `_el` lock file no live process holds,
/// as `fastdds shm clean` does. Returns the paths removed.
std::vector<std::string> clean_zombie_shm_transport_files(
    const std::filesystem::path& dir = "/dev/shm");

/// @brief Both cleanups above; call at process start-up, before creating a participant.
std::vector<std::string> clean_stale_shared_memory(const std::filesystem::path& dir = "/dev/shm");

/// @brief The process id encoded in a data-sharing segment name, or -1 if it has none.
long datasharing_segment_pid(const std::string& file_name);

}  // namespace evfuse::dds
