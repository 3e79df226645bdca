#include "onnx_input.hpp"

#include <fstream>
#include <optional>
#include <set>
#include <string_view>

namespace evfuse::detect::detail {

namespace {

/// @brief One protobuf field: number, wire type and its varint or length-delimited bytes.
struct Field {
  std::uint32_t number = 0;
  int wire = 0;
  std::uint64_t varint = 0;
  std::string_view bytes;
};

/// @brief Walks the fields of one message; next() returns false at the end, and sets `bad` on
/// malformed input (truncated data, groups, field number 0).
class Reader {
 public:
  explicit Reader(std::string_view data) : data_(data) {}

  bool next(Field& f) {
    if (pos_ >= data_.size() || bad) return false;
    std::uint64_t tag = 0;
    if (!varint(tag) || (tag >> 3) == 0 || (tag >> 3) > 0x1fffffff) return fail();
    f.number = static_cast<std::uint32_t>(tag >> 3);
    f.wire = static_cast<int>(tag & 7);
    switch (f.wire) {
      case 0:
        return varint(f.varint) || fail();
      case 1:
        return skip(8);
      case 2: {
        std::uint64_t len = 0;
        if (!varint(len) || len > data_.size() - pos_) return fail();
        f.bytes = data_.substr(pos_, static_cast<std::size_t>(len));
        pos_ += static_cast<std::size_t>(len);
        return true;
      }
      case 5:
        return skip(4);
      default:
        return fail();
    }
  }

  bool bad = false;

 private:
  bool fail() {
    bad = true;
    return false;
  }
  bool skip(std::size_t n) {
    if (n > data_.size() - pos_) return fail();
    pos_ += n;
    return true;
  }
  bool varint(std::uint64_t& v) {
    v = 0;
    for (int shift = 0; shift < 64 && pos_ < data_.size(); shift += 7) {
      const auto b = static_cast<std::uint8_t>(data_[pos_++]);
      v |= static_cast<std::uint64_t>(b & 0x7f) << shift;
      if ((b & 0x80) == 0) return true;
    }
    return false;
  }

  std::string_view data_;
  std::size_t pos_ = 0;
};

/// @brief The length-delimited field `number` of a message (the last one), or nullopt.
std::optional<std::string_view> sub(std::string_view msg, std::uint32_t number, bool& bad) {
  Reader r(msg);
  Field f;
  std::optional<std::string_view> out;
  while (r.next(f)) {
    if (f.number != number) continue;
    if (f.wire != 2) {
      bad = true;
      return std::nullopt;
    }
    out = f.bytes;
  }
  bad = bad || r.bad;
  return out;
}

/// @brief TensorShapeProto.Dimension: dim_value (1) or -1.
std::int64_t dimension(std::string_view msg, bool& bad) {
  Reader r(msg);
  Field f;
  std::int64_t v = -1;
  while (r.next(f)) {
    if (f.number == 1 && f.wire == 0) v = static_cast<std::int64_t>(f.varint);
  }
  bad = bad || r.bad;
  return v > 0 ? v : -1;
}

/// @brief ValueInfoProto -> name and type.tensor_type.shape.dim.
OnnxInput value_info(std::string_view msg, bool& bad) {
  OnnxInput in;
  if (auto name = sub(msg, 1, bad)) in.name = std::string(*name);
  const auto type = sub(msg, 2, bad);
  const auto tensor = type ? sub(*type, 1, bad) : std::nullopt;
  const auto shape = tensor ? sub(*tensor, 2, bad) : std::nullopt;
  if (!shape) return in;
  Reader r(*shape);
  Field f;
  while (r.next(f)) {
    if (f.number == 1 && f.wire == 2) in.dims.push_back(dimension(f.bytes, bad));
  }
  bad = bad || r.bad;
  return in;
}

/// @brief GraphProto -> its inputs (11) and initializer names (5: TensorProto.name = 8).
std::optional<OnnxInput> first_input(std::string_view graph, bool& bad) {
  std::vector<OnnxInput> inputs;
  std::set<std::string, std::less<>> initializers;
  Reader r(graph);
  Field f;
  while (r.next(f)) {
    if ((f.number == 5 || f.number == 11) && f.wire != 2) bad = true;
    if (f.number == 5 && f.wire == 2) {
      if (auto name = sub(f.bytes, 8, bad)) initializers.emplace(*name);
    } else if (f.number == 11 && f.wire == 2) {
      inputs.push_back(value_info(f.bytes, bad));
    }
  }
  bad = bad || r.bad;
  for (auto& in : inputs) {
    if (initializers.count(in.name) == 0) return std::move(in);
  }
  return std::nullopt;
}

}  // namespace

std::string dims_text(const std::vector<std::int64_t>& dims) {
  std::string s;
  for (auto d : dims) s += (s.empty() ? "" : "x") + (d > 0 ? std::to_string(d) : "?");
  return s.empty() ? "scalar" : s;
}

Result<OnnxInput> parse_onnx_input(const std::string& bytes) {
  Reader r(bytes);
  Field f;
  bool ir_version = false;
  bool bad = false;
  std::optional<std::string_view> graph;
  while (r.next(f)) {
    if (f.number == 1) ir_version = f.wire == 0;
    if (f.number == 7) {
      if (f.wire != 2) bad = true;
      graph = f.bytes;
    }
  }
  if (r.bad || bad || bytes.empty()) return Error{"not an ONNX model (no protobuf message)"};
  if (!ir_version || !graph) return Error{"not an ONNX model (no ir_version or graph)"};
  auto input = first_input(*graph, bad);
  if (bad) return Error{"not an ONNX model (malformed graph)"};
  if (!input) return Error{"not an ONNX model (the graph has no input)"};
  return std::move(*input);
}

Result<OnnxInput> read_onnx_input(const std::filesystem::path& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (ec || !in) return Error{path.string() + ": cannot open the model file"};
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (!in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()))) {
    return Error{path.string() + ": cannot read the model file"};
  }
  auto parsed = parse_onnx_input(bytes);
  if (!parsed) return Error{path.string() + ": " + parsed.error().message};
  return parsed;
}

}  // namespace evfuse::detect::detail
