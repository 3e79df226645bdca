#include <cstdlib>
#include <iostream>

#include "commands.hpp"

namespace evfuse::cli {

std::filesystem::path default_profiles() {
  if (const char* env = std::getenv("EVFUSE_DDS_PROFILES"); env != nullptr && *env != 0) return env;
  if (std::filesystem::exists(EVFUSE_INSTALLED_PROFILES)) return EVFUSE_INSTALLED_PROFILES;
  return EVFUSE_SOURCE_PROFILES;
}

}  // namespace evfuse::cli

int main(int argc, char** argv) {
  CLI::App app{"evfuse: event + RGB camera calibration and fusion for roadside perception"};
  app.set_version_flag("--version", EVFUSE_VERSION);
  app.require_subcommand(1);
  int exit_code = 0;
  evfuse::cli::add_inspect(app, exit_code);
  evfuse::cli::add_intrinsics(app, exit_code);
  evfuse::cli::add_simulate(app, exit_code);
  evfuse::cli::add_calibrate(app, exit_code);
  evfuse::cli::add_eval(app, exit_code);
  evfuse::cli::add_frames(app, exit_code);
  evfuse::cli::add_perturb_labels(app, exit_code);
  evfuse::cli::add_detect(app, exit_code);
  evfuse::cli::add_fuse(app, exit_code);
  evfuse::cli::add_motion(app, exit_code);
  evfuse::cli::add_viz(app, exit_code);
  evfuse::cli::add_blend(app, exit_code);
  evfuse::cli::add_label(app, exit_code);
  evfuse::cli::add_record(app, exit_code);
  evfuse::cli::add_replay(app, exit_code);
  evfuse::cli::add_mcap(app, exit_code);
  evfuse::cli::add_listen(app, exit_code);
  evfuse::cli::add_bench(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help / --version exit 0; every bad command line exits 2 (one line from CLI11).
    return app.exit(e) == 0 ? 0 : 2;
  }
  // Output that never arrived (a full disk, a closed pipe, /dev/full) is a failed run.
  std::cout.flush();
  if (!std::cout) {
    std::cerr << "evfuse: cannot write standard output\n";
    return exit_code != 0 ? exit_code : 1;
  }
  return exit_code;
}
