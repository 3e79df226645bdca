#pragma once
/// @file
/// @brief Subcommands of the `evfuse` program. Each add_* registers its CLI11 subcommand and the
/// code that runs it; the callback stores the process exit code in `exit_code`.

#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

namespace evfuse::cli {

/// @brief The XML profile file: --profiles, $EVFUSE_DDS_PROFILES, the installed copy, the source.
std::filesystem::path default_profiles();

void add_bench(CLI::App& app, int& exit_code);
void add_inspect(CLI::App& app, int& exit_code);
void add_intrinsics(CLI::App& app, int& exit_code);
/// @brief `evfuse simulate`: synthetic recording with ground truth (see cmd_simulate.cpp).
void add_simulate(CLI::App& app, int& exit_code);
void add_bench_events(CLI::App& bench, int& exit_code);
/// @brief `evfuse bench motion`: ms per RGB frame of the motion stages (see cmd_bench_motion.cpp).
void add_bench_motion(CLI::App& bench, int& exit_code);
/// @brief `evfuse calibrate`: targetless event -> RGB calibration (see cmd_calibrate.cpp).
void add_calibrate(CLI::App& app, int& exit_code);
/// @brief `evfuse bench calibrate`: seconds per frame pair and per calibration.
void add_bench_calibrate(CLI::App& bench, int& exit_code);
/// @brief `evfuse eval`: AP / precision / recall per class and group (see cmd_eval.cpp).
void add_eval(CLI::App& app, int& exit_code);
/// @brief `evfuse perturb-labels`: simulated detections from ground truth (see cmd_eval.cpp).
void add_perturb_labels(CLI::App& app, int& exit_code);
/// @brief `evfuse bench eval`: seconds to evaluate N boxes.
void add_bench_eval(CLI::App& bench, int& exit_code);

/// @brief `evfuse frames`: event_frames' frames at RGB stamps, offline (see cmd_frames.cpp).
void add_frames(CLI::App& app, int& exit_code);

/// @brief `evfuse detect`: the detector's core on images or a video -> OpenLABEL (cmd_detect.cpp).
void add_detect(CLI::App& app, int& exit_code);
/// @brief `evfuse bench detect`: ms per frame of letterbox, inference and decode + NMS.
void add_bench_detect(CLI::App& bench, int& exit_code);

/// @brief `evfuse fuse`: SLF / STLF of RGB and event detections, offline (cmd_fuse.cpp).
void add_fuse(CLI::App& app, int& exit_code);
/// @brief `evfuse motion`: the motion service's masks of a folder of RGB frames (cmd_motion.cpp).
void add_motion(CLI::App& app, int& exit_code);
/// @brief `evfuse blend`: Early Fusion of RGB and aligned event frame folders (cmd_blend.cpp).
void add_blend(CLI::App& app, int& exit_code);
/// @brief `evfuse label`: a pseudo-labelled dataset (triplets, L-RGB, L-EB, YOLO layout).
void add_label(CLI::App& app, int& exit_code);
/// @brief `evfuse viz`: fused objects drawn on RGB and/or event frames (cmd_viz.cpp).
void add_viz(CLI::App& app, int& exit_code);
/// @brief `evfuse bench fusion`: ms per frame of SLF and STLF, and of the assignment solver.
void add_bench_fusion(CLI::App& bench, int& exit_code);

/// @brief `evfuse record`: evfuse topics to MCAP, the recorder service's code (cmd_record.cpp).
void add_record(CLI::App& app, int& exit_code);
/// @brief `evfuse replay`: an MCAP recording back into DDS at its timing (cmd_replay.cpp).
void add_replay(CLI::App& app, int& exit_code);
/// @brief `evfuse mcap info|export|recover` (cmd_mcap.cpp).
void add_mcap(CLI::App& app, int& exit_code);
/// @brief `evfuse listen`: the traffic-control-center consumer (cmd_listen.cpp).
void add_listen(CLI::App& app, int& exit_code);

}  // namespace evfuse::cli
