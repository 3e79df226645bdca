#include "application.hpp"

int main(int argc, char** argv) {
  return evfuse::service::service_main(
      argc, argv,
      {"motion", "Motion masks of RGB frames (frame difference, KNN, camera-shake rejection)"},
      evfuse::motion::run);
}
