#include "evfuse/service/instance_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace evfuse::service {

namespace {

std::string read_pid(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "unknown";
}

// The lock protects the file the path names now: a holder that unlinked it at exit leaves an
// inode nobody else will find.
bool still_linked(int fd, const std::filesystem::path& path) {
  struct stat a {
  }, b{};
  return ::fstat(fd, &a) == 0 && ::stat(path.c_str(), &b) == 0 && a.st_ino == b.st_ino &&
         a.st_dev == b.st_dev;
}

}  // namespace

Result<InstanceLock> InstanceLock::acquire(int domain_id, const std::string& name,
                                           const std::filesystem::path& dir) {
  const auto path = dir / ("evfuse_instance_d" + std::to_string(domain_id) + "_" + name + ".lock");
  for (int attempt = 0; attempt < 10; ++attempt) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0660);
    if (fd < 0) return Error{"cannot create " + path.string() + ": " + std::strerror(errno)};
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const std::string pid = read_pid(fd);
      ::close(fd);
      return Error{"another instance named '" + name + "' runs on DDS domain " +
                   std::to_string(domain_id) + " (pid " + pid + ", lock " + path.string() +
                   "); give each instance its own service.name"};
    }
    if (!still_linked(fd, path)) {
      ::close(fd);
      continue;
    }
    const std::string pid = std::to_string(::getpid());
    const bool wrote = ::ftruncate(fd, 0) == 0 &&
                       ::pwrite(fd, pid.data(), pid.size(), 0) == static_cast<ssize_t>(pid.size());
    static_cast<void>(wrote);  // the pid only serves the message; the lock holds regardless
    return InstanceLock(fd, path);
  }
  return Error{"cannot lock " + path.string() + ": it keeps being replaced"};
}

InstanceLock::~InstanceLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());
  ::close(fd_);
}

}  // namespace evfuse::service
