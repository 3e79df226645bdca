#pragma once
/// @file
/// @brief Class names of a model's class ids, from a YAML file:
/// @code
///   classes: [PEDESTRIAN, BICYCLE, CAR, MOTORCYCLE, BUS, TRUCK, EMERGENCY_VEHICLE]
/// @endcode

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "evfuse/core/result.hpp"

namespace evfuse::detect {

/// @brief Class id -> TUMTraf class name (upper case, unique, non-empty).
struct ClassMap {
  std::vector<std::string> names;

  /// @brief The default: the seven TUMTraf classes above (deploy/config/classes.yaml).
  static ClassMap tumtraf();
  /// @brief Reads a class-map YAML (only the key `classes`; errors name the file and line).
  static Result<ClassMap> load(const std::filesystem::path& path);
  /// @brief The id of a name, or nullopt.
  std::optional<int> id(const std::string& name) const;
  /// @brief names[id], or "CLASS_<id>" outside the map.
  std::string name(int id) const;
};

}  // namespace evfuse::detect
