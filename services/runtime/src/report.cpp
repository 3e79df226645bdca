#include "evfuse/service/report.hpp"

#include "evfuse/core/atomic_file.hpp"

namespace evfuse::service {

Status write_report(const std::filesystem::path& path, const nlohmann::json& report) {
  if (path.empty()) return {};
  return write_file_atomically(path, report.dump(2) + "\n");
}

}  // namespace evfuse::service
