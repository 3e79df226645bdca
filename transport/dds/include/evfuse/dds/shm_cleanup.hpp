#pragma once
/// @file
/// @brief Removes Fast DDS shared-memory files left in /dev/shm by evfuse processes that died
/// (SIGKILL, crash), and keeps evfuse's own segments private to its user and group.
///
/// Only evfuse's own data-sharing segments are ever deleted: each evfuse participant holds an
/// flock on `evfuse_owner_<guid prefix>.lock` for its life, and a segment is stale when the lock
/// of its GUID prefix is free. flock works across PID namespaces that share /dev/shm, so live
/// segments of programs in other containers (or of non-evfuse Fast DDS programs) are never
/// touched. `fastdds shm clean` does not remove data-sharing segments at all.

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "evfuse/core/result.hpp"

namespace evfuse::dds {

/// @brief Proof of life of one participant's data-sharing segments (see the file comment).
class OwnerLock {
 public:
  /// @brief Creates and locks `dir/evfuse_owner_<prefix_hex>.lock` (atomically: lock, then
  /// rename into place). `prefix_hex`: the participant's GUID prefix as 24 hex digits.
  static Result<OwnerLock> acquire(const std::string& prefix_hex,
                                   const std::filesystem::path& dir = "/dev/shm");
  OwnerLock(OwnerLock&& o) noexcept : fd_(o.fd_), path_(std::move(o.path_)) { o.fd_ = -1; }
  OwnerLock(const OwnerLock&) = delete;
  OwnerLock& operator=(const OwnerLock&) = delete;
  OwnerLock& operator=(OwnerLock&&) = delete;
  /// @brief Removes the lock file (the segments are gone by then).
  ~OwnerLock();
  const std::filesystem::path& path() const { return path_; }

 private:
  OwnerLock(int fd, std::filesystem::path path) : fd_(fd), path_(std::move(path)) {}
  int fd_ = -1;
  std::filesystem::path path_;
};

/// @brief Deletes the `fast_datasharing_<prefix>_*` files of every evfuse owner lock in `dir`
/// that no live process holds, and the lock file. Returns the paths removed.
std::vector<std::string> clean_stale_datasharing_segments(
    const std::filesystem::path& dir = "/dev/shm");

/// @brief Sets `mode` on every Fast DDS or evfuse file in `shm_dir` that this process maps or
/// holds open and owns (data-sharing pools, transport segments, ports, their locks and
/// semaphores); Fast DDS creates them 0644. Returns the number of files changed.
int restrict_own_shared_memory(mode_t mode, const std::filesystem::path& shm_dir = "/dev/shm");

/// @brief Deletes zombie Fast DDS shared-memory transport files in `dir` (segments
/// `fastrtps_<id>` and ports `fastrtps_portN`): those whose `_el` lock file no live process holds,
/// as `fastdds shm clean` does. Returns the paths removed.
std::vector<std::string> clean_zombie_shm_transport_files(
    const std::filesystem::path& dir = "/dev/shm");

/// @brief Both cleanups above; call at process start-up, before creating a participant.
std::vector<std::string> clean_stale_shared_memory(const std::filesystem::path& dir = "/dev/shm");

/// @brief A GUID prefix as 24 lower-case hex digits (the spelling of owner lock names).
std::string guid_prefix_hex(const std::uint8_t (&bytes)[12]);

/// @brief The GUID prefix of a data-sharing segment name as 24 hex digits, or "" if it has none.
std::string datasharing_segment_prefix(const std::string& file_name);

}  // namespace evfuse::dds
