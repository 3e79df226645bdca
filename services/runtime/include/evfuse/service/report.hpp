#pragma once
/// @file
/// @brief The run report a service writes at exit (output.report_path): one JSON object,
/// written to a temporary file beside the target and renamed, so a reader never sees half a file.

#include <filesystem>

#include <nlohmann/json.hpp>

#include "evfuse/core/result.hpp"

namespace evfuse::service {

/// @brief Writes `report` (indented, newline-terminated) to `path` atomically; the error names
/// the path and the cause. An empty path writes nothing.
Status write_report(const std::filesystem::path& path, const nlohmann::json& report);

}  // namespace evfuse::service
