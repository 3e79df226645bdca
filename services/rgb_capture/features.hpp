#pragma once
/// @file
/// @brief GenICam feature names differ between vendors: Basler's GigE ace cameras use
/// AcquisitionFrameRateAbs / ExposureTimeAbs / GainRaw where the SFNC says AcquisitionFrameRate /
/// ExposureTime / Gain. This layer maps each setting to the first name the device implements.

#include <array>
#include <functional>
#include <string>
#include <string_view>

#include "evfuse/core/result.hpp"

typedef struct _ArvDevice ArvDevice;  // NOLINT(modernize-use-using): matches Aravis' typedef

namespace evfuse::rgb_capture {

/// @brief A camera setting evfuse changes, independent of the vendor's name for it.
enum class Setting : std::uint8_t {
  kFrameRate,        ///< frames per second
  kFrameRateEnable,  ///< boolean that makes the frame rate effective (Basler)
  kExposure,         ///< microseconds
  kExposureAuto,     ///< enumeration, set to Off
  kGain,             ///< camera units (raw or dB)
  kGainAuto,         ///< enumeration, set to Off
  kPacketSize,       ///< GVSP packet size, bytes
  kPacketDelay,      ///< GVSP inter-packet delay, ticks
};

/// @brief Candidate names of a setting, in order of preference (vendor name first).
const std::array<std::string_view, 2>& candidates(Setting s);
/// @brief Human name of a setting for messages ("frame rate").
std::string_view describe(Setting s);

/// @brief The first candidate for which `implemented(name)` holds; "" if none.
std::string resolve(Setting s, const std::function<bool(std::string_view)>& implemented);

/// @brief Sets settings on one Aravis device through resolve(); integer features are rounded.
class FeatureLayer {
 public:
  explicit FeatureLayer(ArvDevice* device) : device_(device) {}

  /// @brief The device's name for `s`, or "" when it has none.
  std::string name(Setting s) const;
  /// @brief Sets a numeric setting; errors name the setting, the feature and the value.
  Status set_number(Setting s, double value) const;
  /// @brief Reads a numeric setting back.
  Result<double> get_number(Setting s) const;
  /// @brief Sets an enumeration (string) or boolean setting when the device has it; a device
  /// without it is not an error (returns true), a refused value is.
  Status set_if_present(Setting s, std::string_view value) const;

 private:
  ArvDevice* device_;
};

}  // namespace evfuse::rgb_capture
