#include "evfuse/dds/shm_cleanup.hpp"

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

}  // namespace evfuse::dds
