#include "evfuse/dds/shm_cleanup.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>
#include <system_error>

namespace evfuse::dds {

namespace {

constexpr std::string_view kPrefix = "fast_datasharing_";
constexpr std::string_view kOwnerPrefix = "evfuse_owner_";

// Fast DDS 2.9 GUID prefix: vendor(2) host(2) pid-low-16 (2, little-endian) random(2) id(4).
// Segment names spell it as 12 dot-separated hex bytes, then "_" and the entity id.
bool parse_prefix_bytes(const std::string& name, std::uint8_t (&bytes)[12]) {
  if (name.compare(0, kPrefix.size(), kPrefix) != 0) return false;
  std::size_t pos = kPrefix.size();
  for (int i = 0; i < 12; ++i) {
    if (pos + 2 > name.size()) return false;
    char* end = nullptr;
    const std::string hex = name.substr(pos, 2);
    const unsigned long v = std::strtoul(hex.c_str(), &end, 16);
    if (end != hex.c_str() + 2) return false;
    bytes[i] = static_cast<std::uint8_t>(v);
    pos += 2;
    const char sep = pos < name.size() ? name[pos] : '\0';
    if (sep != (i == 11 ? '_' : '.')) return false;
    ++pos;
  }
  return true;
}

// "evfuse_owner_<24 hex>.lock" -> the hex, else "".
std::string owner_lock_prefix(const std::string& n) {
  constexpr std::size_t kLen = kOwnerPrefix.size() + 24 + 5;
  if (n.size() != kLen || n.compare(0, kOwnerPrefix.size(), kOwnerPrefix) != 0 ||
      n.compare(n.size() - 5, 5, ".lock") != 0) {
    return "";
  }
  const std::string hex = n.substr(kOwnerPrefix.size(), 24);
  return hex.find_first_not_of("0123456789abcdef") == std::string::npos ? hex : "";
}

bool is_evfuse_or_fastdds(const std::string& n) {
  for (std::string_view p : {"fastrtps_", "fast_datasharing_", "sem.fastrtps_", "evfuse_"}) {
    if (n.compare(0, p.size(), p) == 0) return true;
  }
  return false;
}

bool lock_is_free(const std::filesystem::path& lock_file) {
  const int fd = ::open(lock_file.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return false;
  const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  ::close(fd);  // releases the lock
  return free;
}

bool is_transport_lock(const std::string& n) {
  if (n.size() < 12 || n.compare(0, 9, "fastrtps_") != 0 ||
      n.compare(n.size() - 3, 3, "_el") != 0) {
    return false;
  }
  const std::string id = n.substr(9, n.size() - 12);
  if (id.compare(0, 4, "port") == 0) {
    return id.size() > 4 && id.find_first_not_of("0123456789", 4) == std::string::npos;
  }
  return id.size() == 16 && id.find_first_not_of("0123456789abcdef") == std::string::npos;
}

}  // namespace

std::string guid_prefix_hex(const std::uint8_t (&bytes)[12]) {
  std::string out;
  char buf[3];
  for (unsigned b : bytes) {
    std::snprintf(buf, sizeof buf, "%02x", b);
    out += buf;
  }
  return out;
}

std::string datasharing_segment_prefix(const std::string& file_name) {
  std::uint8_t b[12];
  if (!parse_prefix_bytes(file_name, b)) return "";
  return guid_prefix_hex(b);
}

Result<OwnerLock> OwnerLock::acquire(const std::string& prefix, const std::filesystem::path& dir) {
  const auto path = dir / (std::string(kOwnerPrefix) + prefix + ".lock");
  const auto tmp = dir / (path.filename().string() + ".new");
  const int fd = ::open(tmp.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0660);
  if (fd < 0) return Error{"cannot create " + tmp.string() + ": " + std::strerror(errno)};
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0 || ::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    ::unlink(tmp.c_str());
    return Error{"cannot lock " + path.string() + ": " + why};
  }
  return OwnerLock(fd, path);
}

OwnerLock::~OwnerLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());
  ::close(fd_);
}

std::vector<std::string> clean_stale_datasharing_segments(const std::filesystem::path& dir) {
  std::vector<std::string> removed;
  std::error_code ec;
  std::set<std::string> dead;
  std::vector<std::filesystem::path> segments;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (const std::string prefix = owner_lock_prefix(n); !prefix.empty()) {
      if (lock_is_free(e.path())) dead.insert(prefix);
    } else if (!datasharing_segment_prefix(n).empty()) {
      segments.push_back(e.path());
    }
  }
  for (const auto& f : segments) {
    if (!dead.count(datasharing_segment_prefix(f.filename().string()))) continue;
    if (std::filesystem::remove(f, ec)) removed.push_back(f.string());
  }
  for (const auto& prefix : dead) {
    const auto lock = dir / (std::string(kOwnerPrefix) + prefix + ".lock");
    if (std::filesystem::remove(lock, ec)) removed.push_back(lock.string());
  }
  return removed;
}

int restrict_own_shared_memory(mode_t mode, const std::filesystem::path& shm_dir) {
  std::set<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/fd", ec)) {
    const auto target = std::filesystem::read_symlink(e.path(), ec);
    if (!ec && target.parent_path() == shm_dir) files.insert(target);
  }
  if (FILE* maps = std::fopen("/proc/self/maps", "re")) {
    char line[4096];
    while (std::fgets(line, sizeof line, maps) != nullptr) {
      const char* slash = std::strchr(line, '/');
      if (slash == nullptr) continue;
      std::string path(slash);
      if (!path.empty() && path.back() == '\n') path.pop_back();
      if (std::filesystem::path(path).parent_path() == shm_dir) files.insert(path);
    }
    std::fclose(maps);
  }
  int changed = 0;
  for (const auto& f : files) {
    struct stat st {};
    if (!is_evfuse_or_fastdds(f.filename().string()) || ::stat(f.c_str(), &st) != 0 ||
        st.st_uid != ::geteuid() || (st.st_mode & 07777) == mode) {
      continue;
    }
    if (::chmod(f.c_str(), mode) == 0) ++changed;
  }
  return changed;
}

std::vector<std::string> clean_zombie_shm_transport_files(const std::filesystem::path& dir) {
  std::vector<std::string> removed;
  std::error_code ec;
  std::vector<std::string> locks;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (is_transport_lock(n)) locks.push_back(n);
  }
  for (const auto& lock : locks) {
    if (!lock_is_free(dir / lock)) continue;
    const std::string base = lock.substr(0, lock.size() - 3);
    for (const auto& f : {base, lock, "sem." + base + "_mutex"}) {
      if (std::filesystem::remove(dir / f, ec)) removed.push_back((dir / f).string());
    }
  }
  return removed;
}

std::vector<std::string> clean_stale_shared_memory(const std::filesystem::path& dir) {
  auto removed = clean_stale_datasharing_segments(dir);
  auto more = clean_zombie_shm_transport_files(dir);
  removed.insert(removed.end(), more.begin(), more.end());
  return removed;
}

}  // namespace evfuse::dds
