#include "evfuse/config/issues.hpp"

#include <unistd.h>

#include <sstream>

namespace evfuse::config {

void require_positive(Issues& issues, const std::string& key, double value) {
  if (!(value > 0)) {
    std::ostringstream os;
    os << "expected a value > 0, got " << value;
    issues.push_back({key, os.str()});
  }
}

void require_range(Issues& issues, const std::string& key, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) {
    std::ostringstream os;
    os << "expected a value in [" << lo << ", " << hi << "], got " << value;
    issues.push_back({key, os.str()});
  }
}

void require_start_time(Issues& issues, const std::string& key, Timestamp start) {
  if (start.time_since_epoch().count() == 0) return;
  const Timestamp now = CommonClock::now();
  if (start >= now - std::chrono::seconds(60) && start <= now + std::chrono::hours(24 * 30)) return;
  std::ostringstream os;
  os.precision(15);
  os << "expected 0 (start now) or a Unix time within [now - 60 s, now + 30 days] (now is "
     << std::chrono::duration<double>(now.time_since_epoch()).count() << "), got "
     << std::chrono::duration<double>(start.time_since_epoch()).count();
  issues.push_back({key, os.str()});
}

void require_writable_file(Issues& issues, const std::string& key,
                           const std::filesystem::path& file) {
  if (file.empty()) return;
  const std::filesystem::path dir = file.parent_path().empty() ? "." : file.parent_path();
  const std::string got = "'" + file.string() + "'";
  if (std::filesystem::is_directory(file)) {
    issues.push_back({key, "expected a file, got the folder " + got});
  } else if (!std::filesystem::is_directory(dir)) {
    issues.push_back({key, "expected a file in an existing folder, got " + got});
  } else if (access(dir.c_str(), W_OK) != 0) {
    issues.push_back({key, "expected a file in a writable folder, got " + got});
  }
}

std::uint64_t physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0
             ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page)
             : 0;
}

void require_memory(Issues& issues, const std::string& key, double implied_bytes,
                    const std::string& formula) {
  const double ram = static_cast<double>(physical_memory_bytes());
  if (ram <= 0 || implied_bytes <= ram / 2) return;
  std::ostringstream os;
  os.precision(3);
  os << "implies " << implied_bytes / 1e9 << " GB (" << formula << "), more than half of this "
     << "machine's " << ram / 1e9 << " GB of memory";
  issues.push_back({key, os.str()});
}

void require_one_of(Issues& issues, const std::string& key, const std::string& value,
                    const std::vector<std::string>& allowed) {
  for (const auto& a : allowed) {
    if (a == value) return;
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  issues.push_back({key, "expected one of {" + list + "}, got '" + value + "'"});
}

}  // namespace evfuse::config
