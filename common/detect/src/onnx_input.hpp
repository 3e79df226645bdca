#pragma once
/// @file
/// @brief The input tensor of an .onnx file, read from its protobuf wire format (OpenCV 4.6 has
/// no query for an ONNX model's input shape).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "evfuse/core/result.hpp"

namespace evfuse::detect::detail {

/// @brief The model's first graph input that is not an initializer.
struct OnnxInput {
  std::string name;
  std::vector<std::int64_t> dims;  ///< -1 = dynamic (dim_param or unset).
};

/// @brief "1x3x640x640", "1x3x?x?".
std::string dims_text(const std::vector<std::int64_t>& dims);

/// @brief Parses ModelProto.graph.input of `bytes`; an Error "not an ONNX model (...)" when the
/// bytes are no ModelProto with a graph and an input.
Result<OnnxInput> parse_onnx_input(const std::string& bytes);

/// @brief Reads `path` and parses it (errors name the file).
Result<OnnxInput> read_onnx_input(const std::filesystem::path& path);

}  // namespace evfuse::detect::detail
