#include <unistd.h>

#include <filesystem>
#include <iostream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "calibrate_run.hpp"
#include "commands.hpp"

namespace evfuse::cli {

namespace {

struct CalibrateOptions {
  CalibrateInputs in;
  std::string out;
  std::string debug_dir;
  std::string eval;
  bool json = false;
};

cv::Scalar colour(int label) {
  if (label < 0) return {90, 90, 90};
  static const cv::Scalar palette[8] = {{0, 0, 255},   {0, 200, 0},    {255, 80, 0},
                                        {0, 220, 220}, {220, 0, 220},  {255, 220, 0},
                                        {0, 128, 255}, {180, 120, 255}};
  return palette[label % 8];
}

void draw_points(cv::Mat& img, const std::vector<cv::Point2f>& pts, const std::vector<int>& labels,
                 int radius) {
  for (std::size_t i = 0; i < pts.size(); ++i) {
    cv::circle(img, pts[i], radius, colour(i < labels.size() ? labels[i] : -1), cv::FILLED);
  }
}

void draw_transformed(cv::Mat& img, const std::vector<cv::Point2f>& pts, const calib::Mat3& t,
                      const cv::Scalar& c) {
  for (const auto& p : pts) cv::circle(img, cv::Point2f(geometry::apply(t, p)), 2, c, cv::FILLED);
}

Status write_debug(const std::filesystem::path& dir, const CalibrateRun& run,
                   const calib::Mat3& prior) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error{"--debug-dir '" + dir.string() + "': " + ec.message()};
  const auto& d = run.result.debug;
  if (d.rgb.empty()) return Error{"--debug-dir: no frame pair was processed"};
  cv::Mat ev(run.event_size, CV_8UC3, cv::Scalar(0, 0, 0));
  draw_points(ev, d.event_points, d.clusters.event.labels, 1);
  cv::Mat rgb = d.rgb.clone() * 0.4;
  draw_points(rgb, d.rgb_points, d.clusters.rgb.labels, 2);
  cv::Mat assign = d.rgb.clone() * 0.4;
  for (const auto& cp : d.clusters.pairs) {
    const cv::Point2d centre = geometry::apply(prior, cp.event_centroid);
    cv::circle(assign, centre, 8, {0, 0, 255}, 2);
    cv::circle(assign, cp.rgb_centroid, 8, {0, 255, 0}, 2);
    cv::line(assign, centre, cp.rgb_centroid, {255, 255, 255}, 2);
  }
  draw_transformed(assign, d.event_points, prior, {0, 0, 200});
  for (const auto& p : d.rgb_points) cv::circle(assign, p, 1, {0, 200, 0}, cv::FILLED);
  cv::Mat icp = d.rgb.clone() * 0.4;
  for (const auto& p : d.rgb_points) cv::circle(icp, p, 2, {0, 255, 0}, cv::FILLED);
  draw_transformed(icp, d.event_points, run.result.edge_transform, {0, 0, 255});
  cv::Mat overlay = d.rgb.clone();
  if (run.result.status == calib::CalibStatus::kOk) {
    // The frame itself is shaken; the transform is for the nominal pose.
    calib::Mat3 t = run.result.transform;
    const calib::Mat3 shift(1, 0, d.shake.x, 0, 1, d.shake.y, 0, 0, 1);
    cv::Mat warped;
    cv::warpPerspective(d.event_edges, warped, cv::Mat(shift * t), d.rgb.size(), cv::INTER_NEAREST);
    overlay.setTo(cv::Scalar(0, 0, 255), warped);
  }
  const std::pair<const char*, const cv::Mat*> files[] = {
      {"clusters_event.png", &ev},         {"clusters_rgb.png", &rgb},
      {"cluster_assignment.png", &assign}, {"icp.png", &icp},
      {"overlay.png", &overlay},           {"event_edges.png", &d.event_edges},
      {"rgb_edges.png", &d.rgb_edges}};
  for (const auto& [name, img] : files) {
    if (!cv::imwrite((dir / name).string(), *img)) {
      return Error{"--debug-dir: cannot write " + (dir / name).string()};
    }
  }
  return {};
}

std::vector<double> row_major(const calib::Mat3& m) { return {m.val, m.val + 9}; }

nlohmann::json summary(const CalibrateRun& run) {
  const auto& r = run.result;
  const bool ok = r.status == calib::CalibStatus::kOk;
  nlohmann::json j{{"status", calib::to_string(r.status)},
                   {"message", r.message},
                   {"model", geometry::to_string(r.model)},
                   {"pairs_used", r.pairs_used},
                   {"frames_used", r.frames_used},
                   {"frames_seen", r.frames_seen},
                   {"candidate_pairs", r.candidate_pairs},
                   {"cluster_pairs", r.cluster_pairs},
                   {"inlier_ratio", r.inlier_ratio},
                   {"edge_chain_error_px", r.edge_error_px},
                   {"refined", r.refined},
                   {"photometric",
                    {{"ran", r.photometric.ran},
                     {"accepted", r.photometric.accepted},
                     {"reason", r.photometric.reason},
                     {"correlation_start", r.photometric.correlation_start},
                     {"correlation_final", r.photometric.correlation_final},
                     {"change_px", r.photometric.change_px},
                     {"intervals", r.photometric.intervals}}},
                   {"shake_rms_px", r.shake_rms_px},
                   {"events", run.events},
                   {"seconds",
                    {{"total", run.seconds_total},
                     {"read_events", run.seconds_read_events},
                     {"frames", r.seconds_edges},
                     {"chain", r.seconds_chain},
                     {"photometric", r.seconds_photometric}}}};
  if (ok) {
    j["transform"] = row_major(r.transform);
    j["edge_chain_transform"] = row_major(r.edge_transform);
    j["reprojection_error_px"] = r.reprojection_error_px;
  }
  return j;
}

int evaluate_existing(const CalibrateOptions& o) {
  auto t = calib::read_transform_yaml(o.out);
  if (!t) {
    std::cerr << "evfuse calibrate: --out '" << o.out << "': " << t.error().message
              << " (a failed calibration has no transform)\n";
    return 2;
  }
  auto doc = config::Document::open(o.out);
  cv::Size size(640, 480);
  if (doc) {
    try {
      size = {doc->root().get<int>("event_width"), doc->root().get<int>("event_height")};
    } catch (const config::ConfigError& e) {
      std::cerr << "evfuse calibrate: " << e.what() << "\n";
      return 2;
    }
  }
  auto e = evaluate_against(o.eval, t.value(), size);
  if (!e) {
    std::cerr << "evfuse calibrate: --eval '" << o.eval << "': " << e.error().message << "\n";
    return 2;
  }
  nlohmann::json j{{"result", o.out}, {"eval", e.value()}};
  std::cout << (o.json ? j.dump() : j.dump(2)) << std::endl;
  return 0;
}

/// @brief --out must name a file in an existing, writable folder (checked before the run).
Status check_out(const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  if (fs::is_directory(out)) return Error{"--out '" + out.string() + "' is a folder"};
  const fs::path dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  if (!fs::is_directory(dir)) {
    return Error{"--out '" + out.string() + "': folder '" + dir.string() + "' does not exist"};
  }
  if (access(dir.c_str(), W_OK) != 0) {
    return Error{"--out '" + out.string() + "': folder '" + dir.string() + "' is not writable"};
  }
  return {};
}

/// @brief Where a run's YAML goes: --out, except that a failed run never replaces a result that
/// holds a transform (it goes to NAME.failed.yaml beside it).
std::filesystem::path result_target(const std::filesystem::path& out, bool ok) {
  if (ok || !std::filesystem::exists(out) || !calib::read_transform_yaml(out).ok()) return out;
  auto failed = out;
  failed.replace_extension(".failed.yaml");
  return failed;
}

int run(const CalibrateOptions& o) {
  if (o.in.rgb.empty() && o.in.events.empty() && !o.eval.empty()) return evaluate_existing(o);
  if (o.in.rgb.empty() || o.in.events.empty()) {
    std::cerr << "evfuse calibrate: --rgb and --events are required (or --eval with an "
                 "existing --out)\n";
    return 2;
  }
  if (Status s = check_out(o.out); !s) {
    std::cerr << "evfuse calibrate: " << s.error().message << "\n";
    return 2;
  }
  auto params = load_calibration_params(o.in);
  if (!params) {
    std::cerr << "evfuse calibrate: " << params.error().message << "\n";
    return 2;
  }
  auto run = run_calibration(o.in, params.value());
  if (!run) {
    std::cerr << "evfuse calibrate: " << run.error().message << "\n";
    return 2;
  }
  const auto& r = run->result;
  const auto target = result_target(o.out, r.status == calib::CalibStatus::kOk);
  if (Status s = calib::write_result_yaml(target, r, run->event_size, run->rgb_size); !s) {
    std::cerr << "evfuse calibrate: --out: " << s.error().message << "\n";
    return 2;
  }
  if (!o.debug_dir.empty()) {
    calib::CalibrationPipeline p(params.value(),
                                 {static_cast<std::uint16_t>(run->event_size.width),
                                  static_cast<std::uint16_t>(run->event_size.height)},
                                 0);
    if (Status s = write_debug(o.debug_dir, run.value(), p.prior(run->rgb_size)); !s) {
      std::cerr << "evfuse calibrate: " << s.error().message << "\n";
    }
  }
  nlohmann::json j = summary(run.value());
  j["out"] = target.string();
  if (!o.eval.empty() && r.status == calib::CalibStatus::kOk) {
    auto e = evaluate_against(o.eval, r.transform, run->event_size);
    auto e_edge = evaluate_against(o.eval, r.edge_transform, run->event_size);
    if (!e || !e_edge) {
      std::cerr << "evfuse calibrate: --eval '" << o.eval
                << "': " << (e ? e_edge.error().message : e.error().message) << "\n";
      return 2;
    }
    j["eval"] = e.value();
    j["eval_edge_chain"] = e_edge.value();
  }
  if (o.json) {
    std::cout << j.dump() << std::endl;
  } else if (r.status == calib::CalibStatus::kOk) {
    std::cout << "calibrated (" << geometry::to_string(r.model) << "): reprojection error "
              << r.reprojection_error_px << " px over " << r.pairs_used << " pairs from "
              << r.frames_used << " frame pairs; photometric "
              << (r.refined ? "accepted" : "not used: " + r.photometric.reason) << "; written to "
              << o.out << "\n";
    if (j.contains("eval")) std::cout << "eval: " << j["eval"].dump() << "\n";
  }
  if (r.status != calib::CalibStatus::kOk) {
    std::cerr << "evfuse calibrate: status " << calib::to_string(r.status) << ": " << r.message
              << " (no transform written; see " << target.string()
              << (target != o.out ? "; the previous result in " + o.out + " is kept" : "") << ")\n";
    return 3;
  }
  return 0;
}

}  // namespace

void add_calibrate(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "calibrate",
      "Targetless event -> RGB calibration from traffic (clusters, point pairs, RANSAC, ICP, "
      "photometric refinement); or --eval of a result against ground truth");
  auto o = std::make_shared<CalibrateOptions>();
  cmd->add_option("--rgb", o->in.rgb, "RGB video file or folder of images (sorted by name)");
  cmd->add_option("--rgb-fps", o->in.rgb_fps,
                  "RGB frame rate, Hz: frame i at i / F (default: the video's own rate)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--rgb-timestamps", o->in.rgb_timestamps,
                  "CSV `frame,t_us` (frame = image file name, or frame index for a video); "
                  "event times share its origin");
  cmd->add_option("--events", o->in.events, "event recording (EVT 2.0/2.1/3.0, DAT, text)");
  cmd->add_option("--out", o->out,
                  "result YAML: status, transform (9 numbers row-major, event px -> RGB px; "
                  "only when status is ok), model, reprojection_error_px, pairs_used, "
                  "frames_used, diagnostics")
      ->required();
  cmd->add_option("--config", o->in.config,
                  "calibration YAML (default: deploy/config/calibration_algorithm.yaml)");
  cmd->add_option("--model", o->in.model, "affine | homography (overrides the config)")
      ->check(CLI::IsMember({"affine", "homography"}));
  cmd->add_option("--mode", o->in.mode,
                  "clusters (paper) | single-object (no clustering, the previous method)")
      ->check(CLI::IsMember({"clusters", "single-object"}));
  cmd->add_option("--clusters", o->in.clusters,
                  "DBSCAN settings: S1 (eps 150/150 px, s_min 2) | S2 (eps event 70, RGB 40, "
                  "s_min 2)")
      ->check(CLI::IsMember({"S1", "S2"}));
  cmd->add_option("--frames", o->in.frames, "read at most N RGB frames (0 = all)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-pairs", o->in.max_pairs,
                  "frame pairs used by the edge chain (0 = all; default: config)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--refine", o->in.refine, "on | off: photometric refinement (default: config)")
      ->check(CLI::IsMember({"on", "off"}));
  cmd->add_option("--debug-dir", o->debug_dir,
                  "write clusters_event.png, clusters_rgb.png, cluster_assignment.png, icp.png, "
                  "overlay.png of the middle frame pair");
  cmd->add_option("--eval", o->eval,
                  "ground truth: a YAML with `transform` (e.g. calibration_gt.yaml; error = mean "
                  "and max distance over a 32x32 grid of the event image, RGB px) or with "
                  "`points: [{event: [x, y], rgb: [x, y]}, ...]` (RMS); without --rgb/--events "
                  "evaluates the existing --out");
  cmd->add_flag("--json", o->json, "print a JSON summary on stdout");
  cmd->add_flag("--quiet", o->in.quiet, "no progress lines on stderr");
  cmd->footer(
      "Exit codes: 0 calibrated (status ok); 2 bad input; 3 calibration failed (status "
      "no_frames, no_events, no_motion, too_few_pairs or degenerate; the YAML then has no "
      "`transform`, only `rejected_transform` when a matrix existed).");
  cmd->callback([o, &exit_code] { exit_code = run(*o); });
}

}  // namespace evfuse::cli
