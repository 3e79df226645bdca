#include "application.hpp"

int main(int argc, char** argv) {
  int exit_code = 0;
  const auto args = evfuse::service::parse_args(
      argc, argv,
      {"event_driver", "Event camera driver: replays recordings and publishes evfuse/events/*"},
      exit_code);
  if (!args) return exit_code;
  evfuse::service::StopSignal stop;
  return evfuse::event_driver::run(*args, stop);
}
