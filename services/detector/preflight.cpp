// Params::preflight(): compiled into the service only (it needs the DDS profile checks), so the
// core library and its unit tests stay free of the transport.
#include "evfuse/dds/participant.hpp"
#include "params.hpp"

namespace evfuse::detector {

config::Issues Params::preflight() const {
  config::Issues issues;
  if (Status s = dds::check_endpoint_profiles(dds.profiles_file,
                                              {{"detections_writer"}, {"sensor_reader"}});
      !s) {
    issues.push_back({"dds.profiles_file", s.error().message});
  }
  if (auto backend = detect::make_backend(detector); !backend) {
    const bool onnx = detector.backend == detect::DetectorParams::Kind::kOnnx;
    issues.push_back({onnx ? "detector.onnx.model" : "detector.backend", backend.error().message});
  }
  return issues;
}

}  // namespace evfuse::detector
