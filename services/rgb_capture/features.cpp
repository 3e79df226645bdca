#include "features.hpp"

#include <arv.h>

#include <cmath>

namespace evfuse::rgb_capture {

namespace {

struct Entry {
  Setting setting;
  std::string_view description;
  std::array<std::string_view, 2> names;
};

constexpr std::array<Entry, 8> kTable{{
    {Setting::kFrameRate, "frame rate", {"AcquisitionFrameRateAbs", "AcquisitionFrameRate"}},
    {Setting::kFrameRateEnable, "frame rate enable", {"AcquisitionFrameRateEnable", ""}},
    {Setting::kExposure, "exposure time", {"ExposureTimeAbs", "ExposureTime"}},
    {Setting::kExposureAuto, "exposure auto", {"ExposureAuto", ""}},
    {Setting::kGain, "gain", {"GainRaw", "Gain"}},
    {Setting::kGainAuto, "gain auto", {"GainAuto", ""}},
    {Setting::kPacketSize, "packet size", {"GevSCPSPacketSize", ""}},
    {Setting::kPacketDelay, "packet delay", {"GevSCPD", ""}},
}};

const Entry& entry(Setting s) { return kTable.at(static_cast<std::size_t>(s)); }

std::string take_message(GError*& error) {
  std::string m = error != nullptr ? error->message : "unknown error";
  g_clear_error(&error);
  return m;
}

}  // namespace

const std::array<std::string_view, 2>& candidates(Setting s) { return entry(s).names; }

std::string_view describe(Setting s) { return entry(s).description; }

std::string resolve(Setting s, const std::function<bool(std::string_view)>& implemented) {
  for (std::string_view n : candidates(s)) {
    if (!n.empty() && implemented(n)) return std::string(n);
  }
  return {};
}

std::string FeatureLayer::name(Setting s) const {
  return resolve(s, [this](std::string_view n) {
    GError* error = nullptr;
    const bool ok = arv_device_is_feature_available(device_, std::string(n).c_str(), &error);
    g_clear_error(&error);
    return ok;
  });
}

Status FeatureLayer::set_number(Setting s, double value) const {
  const std::string feature = name(s);
  if (feature.empty()) {
    return Error{"the camera has no " + std::string(describe(s)) + " feature (tried " +
                 std::string(candidates(s)[0]) + ")"};
  }
  GError* error = nullptr;
  ArvGcNode* node = arv_device_get_feature(device_, feature.c_str());
  if (ARV_IS_GC_FLOAT(node)) {
    arv_device_set_float_feature_value(device_, feature.c_str(), value, &error);
  } else {
    arv_device_set_integer_feature_value(device_, feature.c_str(), std::llround(value), &error);
  }
  if (error != nullptr) {
    return Error{"cannot set " + feature + " = " + std::to_string(value) + ": " +
                 take_message(error)};
  }
  return {};
}

Result<double> FeatureLayer::get_number(Setting s) const {
  const std::string feature = name(s);
  if (feature.empty()) return Error{"the camera has no " + std::string(describe(s)) + " feature"};
  GError* error = nullptr;
  ArvGcNode* node = arv_device_get_feature(device_, feature.c_str());
  const double v = ARV_IS_GC_FLOAT(node)
                       ? arv_device_get_float_feature_value(device_, feature.c_str(), &error)
                       : static_cast<double>(arv_device_get_integer_feature_value(
                             device_, feature.c_str(), &error));
  if (error != nullptr) return Error{"cannot read " + feature + ": " + take_message(error)};
  return v;
}

Status FeatureLayer::set_if_present(Setting s, std::string_view value) const {
  const std::string feature = name(s);
  if (feature.empty()) return {};
  GError* error = nullptr;
  ArvGcNode* node = arv_device_get_feature(device_, feature.c_str());
  if (ARV_IS_GC_BOOLEAN(node)) {
    arv_device_set_boolean_feature_value(device_, feature.c_str(), value == "true", &error);
  } else {
    arv_device_set_string_feature_value(device_, feature.c_str(), std::string(value).c_str(),
                                        &error);
  }
  if (error != nullptr) {
    return Error{"cannot set " + feature + " = " + std::string(value) + ": " + take_message(error)};
  }
  return {};
}

}  // namespace evfuse::rgb_capture
