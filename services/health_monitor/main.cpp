#include "application.hpp"

int main(int argc, char** argv) {
  return evfuse::service::service_main(
      argc, argv,
      {"health_monitor", "Watches evfuse/health: status table, stale services, JSON-lines log"},
      evfuse::health_monitor::run);
}
