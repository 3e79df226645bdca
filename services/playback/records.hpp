#pragma once
/// @file
/// @brief The JSON and OpenLABEL forms of recorded or received samples, shared by
/// `evfuse mcap export` and `evfuse listen` (one rule for each).

#include <cstddef>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "evfuse/core/detection.hpp"
#include "evfuse/detect/class_map.hpp"
#include "evfuse/io/openlabel.hpp"
#include "evfuse/wire/extrinsic.hpp"
#include "evfuse/wire/header.hpp"
#include "evfuse/wire/health.hpp"

namespace evfuse::playback {

/// @brief {"stamp_ns", "seq", "sensor_id"}.
nlohmann::ordered_json meta_json(const wire::Meta& m);
/// @brief Every field of a health sample, header as meta_json().
nlohmann::ordered_json health_json(const wire::HealthReport& h);
/// @brief Header, transform (9 numbers), error, status and inliers of a calibration.
nlohmann::ordered_json extrinsic_json(const wire::Meta& meta, const wire::Extrinsic& e);
/// @brief "rgb", "events", "rgb+events", ... of a SourceMask ("none" when empty).
std::string sources_text(std::uint32_t sources);
/// @brief An OpenLABEL frame keyed `index` at the sample's stamp (microseconds).
io::LabelFrame label_frame(const wire::Meta& m, std::size_t index);
/// @brief A detection as an OpenLABEL object: uid obj_<n>, class name, centre box, score.
io::LabelObject detection_label(const Detection& d, const detect::ClassMap& classes, std::size_t n);
/// @brief A fused object: as a detection, uid track_<id> for tracks, `source` attribute and
/// `track_id`, `vx`, `vy` numbers (as `evfuse fuse` writes them).
io::LabelObject fused_label(const FusedObject& o, const detect::ClassMap& classes, std::size_t n);

}  // namespace evfuse::playback
