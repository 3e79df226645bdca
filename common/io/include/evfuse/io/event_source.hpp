#pragma once
/// @file
/// @brief EventSource: where decoded events come from (a recording, or a live camera driver).
/// FileEventSource is the file-backed implementation used for replay, the demo and tests.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "evfuse/core/event.hpp"
#include "evfuse/core/result.hpp"
#include "evfuse/io/decoder.hpp"
#include "evfuse/io/format.hpp"
#include "evfuse/io/reader.hpp"

namespace evfuse::io {

/// @brief A stream of CD events and trigger edges in non-decreasing sensor time.
class EventSource {
 public:
  virtual ~EventSource() = default;
  /// @brief Appends the next events and triggers; false at the end of the stream.
  virtual Result<bool> next(std::vector<Event>& events, std::vector<TriggerEvent>& triggers) = 0;
  /// @brief Sensor geometry.
  virtual SensorSize geometry() const = 0;
  /// @brief Corrupt words skipped so far (all loops).
  virtual std::uint64_t errors() const = 0;
  /// @brief One line for logs ("file gen3.raw (evt2, 640x480)").
  virtual std::string describe() const = 0;
};

/// @brief Replays a recording. With `loop`, the file restarts at its end and sensor time keeps
/// increasing (each pass is shifted to start 1 ms after the previous one ended).
class FileEventSource final : public EventSource {
 public:
  struct Params {
    std::filesystem::path path;
    std::optional<Format> format;  ///< nullopt: from the header or extension
    SensorSize geometry{};         ///< {0,0}: from the header
    bool loop = false;
    std::size_t chunk_bytes = 1 << 16;
  };
  static Result<std::unique_ptr<FileEventSource>> open(const Params& params);

  Result<bool> next(std::vector<Event>& events, std::vector<TriggerEvent>& triggers) override;
  SensorSize geometry() const override { return geometry_; }
  std::uint64_t errors() const override { return errors_before_ + reader_.stats().errors; }
  std::string describe() const override;
  /// @brief Completed passes through the file.
  std::uint64_t passes() const { return passes_; }

 private:
  explicit FileEventSource(Params p) : params_(std::move(p)) {}
  void shift(std::vector<Event>& events, std::vector<TriggerEvent>& triggers,
             std::size_t first_event, std::size_t first_trigger);

  Params params_;
  EventFileReader reader_;
  SensorSize geometry_{};
  Microseconds offset_{};
  Microseconds first_t_{};
  Microseconds last_t_{};
  bool seen_any_ = false;
  std::uint64_t passes_ = 0;
  std::uint64_t errors_before_ = 0;
};

}  // namespace evfuse::io
