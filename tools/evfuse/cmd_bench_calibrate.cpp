#include <unistd.h>

#include <iostream>

#include "calibrate_run.hpp"
#include "commands.hpp"
#include "evfuse/sim/simulator.hpp"

namespace evfuse::cli {

namespace {

struct BenchCalibrateOptions {
  std::string dir;
  std::string config;
  double seconds = 2;
  std::uint64_t seed = 1;
  bool json = false;
};

int run_bench(const BenchCalibrateOptions& o) {
  std::filesystem::path dir = o.dir;
  std::filesystem::path temp;
  if (dir.empty()) {
    temp = std::filesystem::temp_directory_path() /
           ("evfuse-bench-calibrate-" + std::to_string(getpid()));
    sim::SimParams sp;
    sp.scene.seed = o.seed;
    sp.shake_px = 1.5;
    std::cerr << "bench calibrate: simulating " << o.seconds << " s (seed " << o.seed << ") into "
              << temp << std::endl;
    sp.scene.duration_s = o.seconds;
    if (const auto issues = sp.validate(); !issues.empty()) {
      std::cerr << "evfuse bench calibrate: " << issues.front().key << ": "
                << issues.front().message << "\n";
      return 2;
    }
    auto s = sim::simulate(sp, temp);
    if (!s) {
      std::cerr << "evfuse bench calibrate: " << s.error().message << "\n";
      return 1;
    }
    dir = temp;
  }
  CalibrateInputs in;
  in.rgb = (dir / "rgb").string();
  in.rgb_timestamps = (dir / "rgb_timestamps.csv").string();
  in.events = (dir / "events.raw").string();
  in.config = o.config;
  in.quiet = true;
  auto params = load_calibration_params(in);
  if (!params) {
    std::cerr << "evfuse bench calibrate: " << params.error().message << "\n";
    return 2;
  }
  auto run = run_calibration(in, params.value());
  if (!temp.empty()) std::filesystem::remove_all(temp);
  if (!run) {
    std::cerr << "evfuse bench calibrate: " << run.error().message << "\n";
    return 1;
  }
  const auto& r = run->result;
  const double frames = std::max(1, r.frames_seen);
  const double pairs = std::max(1, r.frames_used);
  nlohmann::json j{
      {"status", calib::to_string(r.status)},
      {"frames", r.frames_seen},
      {"frame_pairs_used", r.frames_used},
      {"photometric_intervals", r.photometric.intervals},
      {"seconds_total", run->seconds_total},
      {"seconds_read_events", run->seconds_read_events},
      {"seconds_per_frame_edges", r.seconds_edges / frames},
      {"seconds_per_frame_pair_chain", r.seconds_chain / pairs},
      {"seconds_per_frame_pair_total",
       (r.seconds_edges + r.seconds_chain + r.seconds_photometric) / pairs},
      {"seconds_chain", r.seconds_chain},
      {"seconds_photometric", r.seconds_photometric},
      {"seconds_calibration", r.seconds_edges + r.seconds_chain + r.seconds_photometric}};
  const auto gt = dir / "calibration_gt.yaml";
  if (r.status == calib::CalibStatus::kOk && o.dir.empty() == false &&
      std::filesystem::exists(gt)) {
    auto e = evaluate_against(gt, r.transform, run->event_size);
    if (e) j["eval_mean_px"] = e.value()["mean_px"];
  }
  std::cout << (o.json ? j.dump() : j.dump(2)) << std::endl;
  return r.status == calib::CalibStatus::kOk ? 0 : 1;
}

}  // namespace

void add_bench_calibrate(CLI::App& bench, int& exit_code) {
  auto* cmd = bench.add_subcommand(
      "calibrate",
      "Seconds per frame pair and per whole calibration (default: a simulated 2 s day scene "
      "with shake)");
  auto o = std::make_shared<BenchCalibrateOptions>();
  cmd->add_option("--dir", o->dir,
                  "an `evfuse simulate` output folder (rgb/, rgb_timestamps.csv, events.raw); "
                  "default: simulate one into a temporary folder");
  cmd->add_option("--config", o->config, "calibration YAML (default: deploy/config)");
  cmd->add_option("--seconds", o->seconds, "simulated seconds when no --dir")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seed", o->seed, "simulation seed when no --dir")->capture_default_str();
  cmd->add_flag("--json", o->json, "print the report as one JSON line");
  cmd->callback([o, &exit_code] { exit_code = run_bench(*o); });
}

}  // namespace evfuse::cli
