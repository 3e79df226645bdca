#pragma once
/// @file
/// @brief Test helpers for a service's deployed YAML (deploy/config/NAME): its text, edits of it,
/// the load error of an edited copy, and the line a key stands on.

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <string>

#include "evfuse/config/document.hpp"

namespace evfuse::test {

/// @brief `s` with the first `from` replaced by `to` (a test failure when `from` is missing).
inline std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

/// @brief deploy/config/NAME, loaded as `Params`.
template <class Params>
class DeployedConfig {
 public:
  explicit DeployedConfig(std::string name) : name_(std::move(name)) {}

  /// @brief The folder of the deployed files.
  static std::string dir() { return EVFUSE_SOURCE_DIR "/deploy/config"; }
  /// @brief The deployed file's path.
  std::string path() const { return dir() + "/" + name_; }
  /// @brief The deployed file's text.
  std::string text() const {
    std::ifstream in(path());
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  /// @brief The load error of `text` as this file in deploy/config/ ("" when it loads).
  std::string error_of(const std::string& text) const {
    auto r = config::load<Params>(config::Document::parse(text, name_, dir()));
    return r.ok() ? "" : r.error().message;
  }
  /// @brief Line number (1-based) of the first line of the deployed file containing `what`.
  int line_of(const std::string& what) const {
    const std::string t = text();
    const auto pos = t.find(what);
    EXPECT_NE(pos, std::string::npos) << what;
    return 1 + static_cast<int>(std::count(t.begin(), t.begin() + static_cast<long>(pos), '\n'));
  }

 private:
  std::string name_;
};

}  // namespace evfuse::test
