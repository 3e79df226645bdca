#include "application.hpp"

int main(int argc, char** argv) {
  int exit_code = 0;
  const auto args = evfuse::service::parse_args(
      argc, argv,
      {"event_frames", "Filters event packets, accumulates frames, aligns them to the RGB image"},
      exit_code);
  if (!args) return exit_code;
  evfuse::service::StopSignal stop;
  return evfuse::event_frames::run(*args, stop);
}
