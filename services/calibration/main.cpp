#include "application.hpp"

int main(int argc, char** argv) {
  return evfuse::service::service_main(
      argc, argv,
      {"calibration",
       "Calibrates the event -> RGB transform from DDS data, publishes it, monitors drift"},
      evfuse::calibration::run);
}
