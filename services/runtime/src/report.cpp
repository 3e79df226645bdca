#include "evfuse/service/report.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>

namespace evfuse::service {

Status write_report(const std::filesystem::path& path, const nlohmann::json& report) {
  if (path.empty()) return {};
  auto tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) return Error{"cannot write run report " + tmp.string() + ": " + std::strerror(errno)};
    out << report.dump(2) << "\n";
    out.flush();
    if (!out) {
      return Error{"cannot write run report " + tmp.string() + ": " + std::strerror(errno)};
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return Error{"cannot write run report " + path.string() + ": " + ec.message()};
  }
  return {};
}

}  // namespace evfuse::service
