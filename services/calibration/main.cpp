#include "application.hpp"

int main(int argc, char** argv) {
  int exit_code = 0;
  const auto args = evfuse::service::parse_args(
      argc, argv,
      {"calibration",
       "Calibrates the event -> RGB transform from DDS data, publishes it, monitors drift"},
      exit_code);
  if (!args) return exit_code;
  evfuse::service::StopSignal stop;
  return evfuse::calibration::run(*args, stop);
}
