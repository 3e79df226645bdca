#include "application.hpp"

int main(int argc, char** argv) {
  int exit_code = 0;
  const auto args = evfuse::service::parse_args(
      argc, argv,
      {"rgb_capture",
       "Captures a GigE Vision camera (Aravis) or replays frames to evfuse/rgb/image"},
      exit_code);
  if (!args) return exit_code;
  evfuse::service::StopSignal stop;
  return evfuse::rgb_capture::run(*args, stop);
}
