#include "evfuse/dds/shm_cleanup.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <set>
#include <system_error>

namespace evfuse::dds {

namespace {

constexpr std::string_view kPrefix = "fast_datasharing_";

// Fast DDS 2.9 GUID prefix: vendor(2) host(2) pid-low-16 (2, little-endian) random(2) id(4).
// Segment names spell it as 12 dot-separated hex bytes, then "_" and the entity id.
bool parse_prefix_bytes(const std::string& name, unsigned (&bytes)[12]) {
  if (name.compare(0, kPrefix.size(), kPrefix) != 0) return false;
  std::size_t pos = kPrefix.size();
  for (int i = 0; i < 12; ++i) {
    if (pos + 2 > name.size()) return false;
    char* end = nullptr;
    const std::string hex = name.substr(pos, 2);
    const unsigned long v = std::strtoul(hex.c_str(), &end, 16);
    if (end != hex.c_str() + 2) return false;
    bytes[i] = static_cast<unsigned>(v);
    pos += 2;
    const char sep = pos < name.size() ? name[pos] : '\0';
    if (sep != (i == 11 ? '_' : '.')) return false;
    ++pos;
  }
  return true;
}

std::set<long> live_pid_low16() {
  std::set<long> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string n = e.path().filename().string();
    char* end = nullptr;
    const long pid = std::strtol(n.c_str(), &end, 10);
    if (end != n.c_str() && *end == '\0') out.insert(pid & 0xFFFF);
  }
  return out;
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

long datasharing_segment_pid(const std::string& file_name) {
  unsigned b[12];
  if (!parse_prefix_bytes(file_name, b)) return -1;
  return static_cast<long>(b[4] | (b[5] << 8));
}

std::vector<std::string> clean_stale_datasharing_segments(const std::filesystem::path& dir) {
  std::vector<std::string> removed;
  std::error_code ec;
  const std::set<long> live = live_pid_low16();
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const long pid = datasharing_segment_pid(e.path().filename().string());
    if (pid < 0 || live.count(pid)) continue;
    if (std::filesystem::remove(e.path(), ec)) removed.push_back(e.path().string());
  }
  return removed;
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
