#include "evfuse/calib/config.hpp"

#include "evfuse/core/atomic_file.hpp"

#include <fstream>
#include <iomanip>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "evfuse/geometry/config.hpp"
#include "evfuse/vision/config.hpp"

namespace evfuse::calib {

namespace {

Dbscan::Params dbscan_from_yaml(const config::Node& n) {
  return {n.get<double>("eps_px"), n.get<int>("min_samples")};
}

EventEdgeExtractor::Params event_edges_from_yaml(const config::Node& n) {
  EventEdgeExtractor::Params p;
  p.window = Microseconds{n.get<std::int64_t>("window_us")};
  p.enhance = n.get<bool>("enhance");
  p.min_votes = n.get<int>("min_votes");
  p.max_points = n.get<int>("max_points");
  p.min_component_px = n.get<int>("min_component_px");
  return p;
}

RgbEdgeExtractor::Params rgb_edges_from_yaml(const config::Node& n) {
  RgbEdgeExtractor::Params p;
  p.motion = vision::motion_from_yaml(n.section("motion"));
  p.canny_low = n.get<double>("canny_low");
  p.canny_high = n.get<double>("canny_high");
  p.blur_kernel = n.get<int>("blur_kernel");
  p.mask_dilate = n.get<int>("mask_dilate");
  p.max_points = n.get<int>("max_points");
  return p;
}

ClusterMatcher::Params clusters_from_yaml(const config::Node& n) {
  ClusterMatcher::Params p;
  const auto mode = n.get<std::string>("mode");
  if (mode == "clusters") {
    p.mode = MatchMode::kClusters;
  } else if (mode == "single_object") {
    p.mode = MatchMode::kSingleObject;
  } else {
    n.fail("mode", "expected one of {clusters, single_object}, got '" + mode + "'");
  }
  p.event = dbscan_from_yaml(n.section("event"));
  p.rgb = dbscan_from_yaml(n.section("rgb"));
  p.min_cluster_points = n.get<int>("min_cluster_points");
  p.max_centroid_distance_px = n.get<double>("max_centroid_distance_px");
  return p;
}

PairMatcher::Params pairs_from_yaml(const config::Node& n) {
  PairMatcher::Params p;
  p.percentile_lo = n.get<double>("percentile_lo");
  p.percentile_hi = n.get<double>("percentile_hi");
  p.outlier_percentile = n.get<double>("outlier_percentile");
  p.outlier_ratio = n.get<double>("outlier_ratio");
  p.min_assignments = n.get<int>("min_assignments");
  p.max_points = n.get<int>("max_points");
  return p;
}

Ransac::Params ransac_from_yaml(const config::Node& n) {
  Ransac::Params p;
  p.threshold_px = n.get<double>("threshold_px");
  p.iterations = n.get<int>("iterations");
  p.confidence = n.get<double>("confidence");
  p.min_inliers = n.get<int>("min_inliers");
  p.seed = n.get<std::uint64_t>("seed");
  return p;
}

Icp::Params icp_from_yaml(const config::Node& n) {
  Icp::Params p;
  p.iterations = n.get<int>("iterations");
  p.max_distance_px = n.get<double>("max_distance_px");
  p.min_distance_px = n.get<double>("min_distance_px");
  p.anneal = n.get<double>("anneal");
  p.tolerance_px = n.get<double>("tolerance_px");
  p.min_pairs = n.get<int>("min_pairs");
  return p;
}

PhotometricRefiner::Params photometric_from_yaml(const config::Node& n) {
  PhotometricRefiner::Params p;
  p.enabled = n.get<bool>("enabled");
  p.sigmas_px = n.get_list<double>("sigmas_px");
  p.iterations = n.get<int>("iterations");
  p.rgb_scale = n.get<double>("rgb_scale");
  p.gamma = n.get<double>("gamma");
  p.log_eps = n.get<double>("log_eps");
  p.max_intervals = n.get<int>("max_intervals");
  p.min_intervals = n.get<int>("min_intervals");
  p.hot_pixel_fraction = n.get<double>("hot_pixel_fraction");
  p.max_change_px = n.get<double>("max_change_px");
  p.min_correlation = n.get<double>("min_correlation");
  p.tolerance_px = n.get<double>("tolerance_px");
  return p;
}

}  // namespace

CalibrationParams calibration_from_yaml(const config::Node& n) {
  CalibrationParams p;
  p.model = geometry::model_from_yaml(n, "model");
  const auto frames = n.section("frames");
  p.first_frame = frames.get<int>("first");
  p.frame_step = frames.get<int>("step");
  p.max_pairs = frames.get<int>("max_pairs");
  const auto prior = n.section("prior");
  const auto kind = prior.get<std::string>("kind");
  if (kind != "fit" && kind != "transform") {
    prior.fail("kind", "expected one of {fit, transform}, got '" + kind + "'");
  }
  p.prior_fit = kind == "fit";
  p.prior = geometry::matrix_from_yaml(prior, "transform");
  p.event_edges = event_edges_from_yaml(n.section("event_edges"));
  p.rgb_edges = rgb_edges_from_yaml(n.section("rgb_edges"));
  const auto stab = n.section("stabilise");
  p.stabilise.enabled = stab.get<bool>("enabled");
  p.stabilise.camera = vision::camera_motion_from_yaml(stab.section("camera_motion"));
  p.clusters = clusters_from_yaml(n.section("clusters"));
  p.pairs = pairs_from_yaml(n.section("pairs"));
  p.ransac = ransac_from_yaml(n.section("ransac"));
  p.icp = icp_from_yaml(n.section("icp"));
  p.photometric = photometric_from_yaml(n.section("photometric"));
  const auto checks = n.section("checks");
  p.min_edge_points = checks.get<int>("min_edge_points");
  p.min_point_pairs = checks.get<int>("min_point_pairs");
  p.min_spread = checks.get<double>("min_spread");
  p.max_scale_ratio = checks.get<double>("max_scale_ratio");
  p.max_scale_variation = checks.get<double>("max_scale_variation");
  p.max_outside_fraction = checks.get<double>("max_outside_fraction");
  p.min_consistency = checks.get<double>("min_consistency");
  return p;
}

CalibrationConfig CalibrationConfig::from_yaml(const config::Node& root) {
  return {calibration_from_yaml(root.section("calibration"))};
}

Status write_result_yaml(const std::filesystem::path& path, const CalibrationResult& r,
                         cv::Size event_size, cv::Size rgb_size, std::string_view source) {
  YAML::Emitter y;
  y.SetDoublePrecision(17);
  y << YAML::BeginMap;
  y << YAML::Key << "format" << YAML::Value << "evfuse.calibration.v1";
  y << YAML::Key << "source" << YAML::Value << std::string(source);
  y << YAML::Key << "status" << YAML::Value << std::string(to_string(r.status));
  y << YAML::Key << "message" << YAML::Value << r.message;
  y << YAML::Key << "model" << YAML::Value << std::string(geometry::to_string(r.model));
  const bool ok = r.status == CalibStatus::kOk;
  const bool have_matrix = r.candidate_pairs > 0 && r.inlier_ratio > 0;
  if (ok) {
    geometry::emit_matrix(y, "transform", r.transform);
    y << YAML::Key << "reprojection_error_px" << YAML::Value << r.reprojection_error_px;
  } else if (have_matrix) {
    geometry::emit_matrix(y, "rejected_transform", r.edge_transform);
  }
  y << YAML::Key << "pairs_used" << YAML::Value << r.pairs_used;
  y << YAML::Key << "frames_used" << YAML::Value << r.frames_used;
  y << YAML::Key << "event_width" << YAML::Value << event_size.width;
  y << YAML::Key << "event_height" << YAML::Value << event_size.height;
  y << YAML::Key << "rgb_width" << YAML::Value << rgb_size.width;
  y << YAML::Key << "rgb_height" << YAML::Value << rgb_size.height;
  y << YAML::Key << "diagnostics" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "frames_seen" << YAML::Value << r.frames_seen;
  y << YAML::Key << "cluster_pairs" << YAML::Value << r.cluster_pairs;
  y << YAML::Key << "candidate_pairs" << YAML::Value << r.candidate_pairs;
  y << YAML::Key << "inlier_ratio" << YAML::Value << r.inlier_ratio;
  y << YAML::Key << "edge_chain_error_px" << YAML::Value << r.edge_error_px;
  if (ok) geometry::emit_matrix(y, "edge_chain_transform", r.edge_transform);
  y << YAML::Key << "shake_rms_px" << YAML::Value << r.shake_rms_px;
  y << YAML::Key << "photometric" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "ran" << YAML::Value << r.photometric.ran;
  y << YAML::Key << "accepted" << YAML::Value << r.photometric.accepted;
  y << YAML::Key << "reason" << YAML::Value << r.photometric.reason;
  y << YAML::Key << "intervals" << YAML::Value << r.photometric.intervals;
  y << YAML::Key << "correlation_start" << YAML::Value << r.photometric.correlation_start;
  y << YAML::Key << "correlation_final" << YAML::Value << r.photometric.correlation_final;
  y << YAML::Key << "change_px" << YAML::Value << r.photometric.change_px;
  y << YAML::Key << "refined_error_px" << YAML::Value
    << (r.refined ? r.reprojection_error_px : 0.0);
  y << YAML::EndMap;
  y << YAML::Key << "seconds" << YAML::Value << YAML::Flow << YAML::BeginMap;
  y << YAML::Key << "edges" << YAML::Value << r.seconds_edges;
  y << YAML::Key << "chain" << YAML::Value << r.seconds_chain;
  y << YAML::Key << "photometric" << YAML::Value << r.seconds_photometric;
  y << YAML::EndMap << YAML::EndMap << YAML::EndMap;
  return write_file_atomically(
      path,
      std::string("# evfuse calibrate: event pixel (x, y, 1) -> RGB pixel, row-major 3x3.\n") +
          y.c_str() + "\n");
}

Result<Mat3> read_transform_yaml(const std::filesystem::path& path) {
  auto doc = config::Document::open(path);
  if (!doc) return doc.error();
  try {
    const auto root = doc.value().root();
    return geometry::matrix_from_yaml(root, "transform");
  } catch (const config::ConfigError& e) {
    return Error{e.what()};
  }
}

Result<bool> is_points_yaml(const std::filesystem::path& path) {
  auto doc = config::Document::open(path);
  if (!doc) return doc.error();
  return doc.value().root().has("points");
}

Result<std::vector<PointPair>> read_points_yaml(const std::filesystem::path& path) {
  try {
    const YAML::Node root = YAML::LoadFile(path.string());
    const YAML::Node pts = root["points"];
    if (!pts || !pts.IsSequence()) {
      return Error{path.string() +
                   ": key 'points': expected a list of {event: [x, y], rgb: [x, y]}"};
    }
    std::vector<PointPair> out;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const auto e = pts[i]["event"], r = pts[i]["rgb"];
      if (!e || !r || !e.IsSequence() || !r.IsSequence() || e.size() != 2 || r.size() != 2) {
        return Error{path.string() + ":" + std::to_string(pts[i].Mark().line + 1) +
                     ": key 'points[" + std::to_string(i) +
                     "]': expected {event: [x, y], rgb: [x, y]}"};
      }
      out.push_back(
          {{e[0].as<double>(), e[1].as<double>()}, {r[0].as<double>(), r[1].as<double>()}});
    }
    return out;
  } catch (const YAML::Exception& e) {
    return Error{path.string() + ": " + e.what()};
  }
}

}  // namespace evfuse::calib
