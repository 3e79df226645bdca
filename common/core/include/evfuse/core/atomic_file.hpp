#pragma once
/// @file
/// @brief Writes a whole file so that a reader never sees half of it: to PATH.tmp beside it, then
/// a rename. A failed write leaves an existing file as it was.

#include <filesystem>
#include <string_view>

#include "evfuse/core/result.hpp"

namespace evfuse {

/// @brief Writes `content` to `path` atomically; the error names the path and the cause.
Status write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace evfuse
