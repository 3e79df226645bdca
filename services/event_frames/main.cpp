#include "application.hpp"

int main(int argc, char** argv) {
  return evfuse::service::service_main(
      argc, argv,
      {"event_frames", "Filters event packets, accumulates frames, aligns them to the RGB image"},
      evfuse::event_frames::run);
}
