#include "evfuse/detect/class_map.hpp"

#include <algorithm>
#include <set>

#include "evfuse/config/document.hpp"

namespace evfuse::detect {

namespace {

bool upper_case_name(const std::string& s) {
  if (s.empty() || s.front() < 'A' || s.front() > 'Z') return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
}

ClassMap read(const config::Node& root) {
  ClassMap map{root.get_list<std::string>("classes")};
  if (map.names.empty()) root.fail("classes", "expected at least one class name");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < map.names.size(); ++i) {
    const std::string& n = map.names[i];
    const std::string at = "class " + std::to_string(i) + " '" + n + "': ";
    if (n.empty()) root.fail("classes", "class " + std::to_string(i) + " is empty");
    if (!upper_case_name(n)) {
      root.fail("classes", at + "expected an upper-case name of A-Z 0-9 _ (TUMTraf classes)");
    }
    if (!seen.insert(n).second) root.fail("classes", at + "given twice");
  }
  return map;
}

}  // namespace

ClassMap ClassMap::tumtraf() {
  return {{"PEDESTRIAN", "BICYCLE", "CAR", "MOTORCYCLE", "BUS", "TRUCK", "EMERGENCY_VEHICLE"}};
}

Result<ClassMap> ClassMap::load(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return Error{path.string() + ": class map not found"};
  }
  auto doc = config::Document::open(path);
  if (!doc) return doc.error();
  try {
    ClassMap map = read(doc.value().root());
    doc.value().check_unknown_keys();
    return map;
  } catch (const config::ConfigError& e) {
    return Error{e.what()};
  }
}

std::optional<int> ClassMap::id(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) return std::nullopt;
  return static_cast<int>(it - names.begin());
}

std::string ClassMap::name(int id) const {
  if (id >= 0 && static_cast<std::size_t>(id) < names.size()) return names[id];
  return "CLASS_" + std::to_string(id);
}

}  // namespace evfuse::detect
