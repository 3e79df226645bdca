#include "application.hpp"

int main(int argc, char** argv) {
  return evfuse::service::service_main(
      argc, argv,
      {"detector", "Object detection on one image stream (ONNX YOLO or event clusters)"},
      evfuse::detector::run);
}
