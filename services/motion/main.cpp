#include "application.hpp"

int main(int argc, char** argv) {
  int exit_code = 0;
  const auto args = evfuse::service::parse_args(
      argc, argv,
      {"motion", "Motion masks of RGB frames (frame difference, KNN, camera-shake rejection)"},
      exit_code);
  if (!args) return exit_code;
  evfuse::service::StopSignal stop;
  return evfuse::motion::run(*args, stop);
}
