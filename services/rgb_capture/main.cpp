#include "application.hpp"

int main(int argc, char** argv) {
  return evfuse::service::service_main(
      argc, argv,
      {"rgb_capture",
       "Captures a GigE Vision camera (Aravis) or replays frames to evfuse/rgb/image"},
      evfuse::rgb_capture::run);
}
