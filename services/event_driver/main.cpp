#include "application.hpp"

int main(int argc, char** argv) {
  return evfuse::service::service_main(
      argc, argv,
      {"event_driver", "Event camera driver: replays recordings and publishes evfuse/events/*"},
      evfuse::event_driver::run);
}
