#pragma once
/// @file
/// @brief One instance per service name and DDS domain on a host: the second one exits 3 at start
/// instead of flipping the health row, overwriting reports and interleaving sequences.

#include <filesystem>
#include <string>

#include "evfuse/core/result.hpp"

namespace evfuse::service {

/// @brief An flock on `dir/evfuse_instance_d<domain>_<name>.lock` held for the process's life
/// (released by the kernel when the process dies, whatever the signal; works across PID
/// namespaces that share `dir`). The file holds the owner's pid for the error message.
class InstanceLock {
 public:
  /// @brief Takes the lock or fails naming the running instance's pid.
  static Result<InstanceLock> acquire(int domain_id, const std::string& name,
                                      const std::filesystem::path& dir = "/dev/shm");
  InstanceLock(InstanceLock&& o) noexcept : fd_(o.fd_), path_(std::move(o.path_)) { o.fd_ = -1; }
  InstanceLock(const InstanceLock&) = delete;
  InstanceLock& operator=(const InstanceLock&) = delete;
  InstanceLock& operator=(InstanceLock&&) = delete;
  ~InstanceLock();

 private:
  InstanceLock(int fd, std::filesystem::path path) : fd_(fd), path_(std::move(path)) {}
  int fd_ = -1;
  std::filesystem::path path_;
};

}  // namespace evfuse::service
