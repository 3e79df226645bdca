#pragma once
/// @file
/// @brief Shared helpers of the integration tests: binaries, unique topics, temp configs.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "evfuse/core/subprocess.hpp"

namespace evfuse::it {

inline const std::string kEvfuse = EVFUSE_BINARY_DIR "/tools/evfuse";
inline const std::string kProfiles = EVFUSE_SOURCE_DIR "/deploy/dds/evfuse_profiles.xml";
inline const std::string kConfigDir = EVFUSE_SOURCE_DIR "/deploy/config";

inline std::string service_binary(const std::string& name) {
  return EVFUSE_BINARY_DIR "/services/" + name + "/evfuse-" + name;
}

inline std::string unique(const std::string& what) {
  return "evfuse/it/" + std::to_string(getpid()) + "/" + what;
}

/// @brief A temporary folder removed at the end of the test.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    path = std::filesystem::temp_directory_path() /
           ("evfuse-it-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name) << text;
    return path / name;
  }
};

/// @brief Arguments of `evfuse bench dds-worker`.
inline std::vector<std::string> worker(const std::string& role, const std::string& topic, int count,
                                       double rate = 50, const std::string& transport = "zero_copy",
                                       const std::string& stream = "frames") {
  return {kEvfuse,
          "bench",
          "dds-worker",
          "--role",
          role,
          "--transport",
          transport,
          "--stream",
          stream,
          "--topic",
          topic,
          "--profiles",
          kProfiles,
          "--count",
          std::to_string(count),
          "--rate",
          std::to_string(rate)};
}

/// @brief Parses the last line of a worker's stdout as JSON.
inline nlohmann::json last_json(const std::string& out) {
  const auto end = out.find_last_not_of('\n');
  const auto start = out.rfind('\n', end);
  return nlohmann::json::parse(out.substr(start == std::string::npos ? 0 : start + 1));
}

inline Subprocess start(const std::vector<std::string>& argv,
                        const std::map<std::string, std::string>& env = {}) {
  auto p = Subprocess::start(argv, env);
  if (!p.ok()) ADD_FAILURE() << p.error().message;
  return std::move(p.value());
}

/// @brief What one `evfuse` command printed and its exit code (-1: still running at the timeout).
struct Outcome {
  int code;
  std::string out, err;
};

/// @brief Runs `evfuse ARGS...` to the end (at most `timeout`).
inline Outcome run_evfuse(const std::vector<std::string>& args,
                          std::chrono::milliseconds timeout = std::chrono::milliseconds(120000)) {
  std::vector<std::string> argv{kEvfuse};
  argv.insert(argv.end(), args.begin(), args.end());
  auto p = start(argv);
  const auto code = p.wait(timeout);
  return {code.value_or(-1), p.out(), p.err()};
}

/// @brief `s` with the first `from` replaced by `to`; a test failure when `from` is missing (the
/// deployed config text changed).
inline std::string replace_once(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << "config text changed: '" << from << "' not found";
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

/// @brief Resident set of a process, MB (-1 when it is gone).
inline double rss_mb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return -1;
}

/// @brief Reads a text file of the repository.
inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace evfuse::it
