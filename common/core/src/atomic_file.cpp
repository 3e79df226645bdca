#include "evfuse/core/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>

namespace evfuse {

Status write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  auto tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc | std::ios::binary);
    if (out) out.write(content.data(), static_cast<std::streamsize>(content.size()));
    if (out) out.flush();
    if (!out) {
      const std::string why = std::strerror(errno);
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      return Error{"cannot write " + tmp.string() + ": " + why};
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return Error{"cannot write " + path.string() + ": " + ec.message()};
  }
  return {};
}

}  // namespace evfuse
