#pragma once
/// @file
/// @brief Event-camera domain types: contrast-detection (CD) events and external triggers.

#include <cstdint>

#include "evfuse/core/time.hpp"

namespace evfuse {

/// @brief Polarity of a CD event: OFF (darker) or ON (brighter).
enum class Polarity : std::uint8_t { kOff = 0, kOn = 1 };

/// @brief One contrast-detection event: sensor time, pixel, polarity. 16 bytes.
struct Event {
  Microseconds t{};
  std::uint16_t x = 0;
  std::uint16_t y = 0;
  Polarity p = Polarity::kOff;

  friend bool operator==(const Event&, const Event&) = default;
};

/// @brief One edge on an external trigger input of the event camera.
struct TriggerEvent {
  Microseconds t{};
  std::uint8_t channel = 0;
  std::uint8_t value = 0;  ///< 1 = rising edge, 0 = falling edge.

  friend bool operator==(const TriggerEvent&, const TriggerEvent&) = default;
};

/// @brief Sensor geometry in pixels.
struct SensorSize {
  std::uint16_t width = 0;
  std::uint16_t height = 0;

  friend bool operator==(const SensorSize&, const SensorSize&) = default;
};

}  // namespace evfuse
