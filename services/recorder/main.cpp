#include "recorder/application.hpp"

int main(int argc, char** argv) {
  return evfuse::service::service_main(
      argc, argv, {"recorder", "Records evfuse topics to MCAP files (zstd chunks, indexed)"},
      evfuse::recorder::run);
}
