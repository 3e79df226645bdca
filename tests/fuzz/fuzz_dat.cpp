// libFuzzer target: dat decoder (see fuzz_decoder.hpp for the checked invariants).

#include "fuzz_decoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return evfuse::io::fuzz::fuzz_decoder(evfuse::io::Format::kDat, data, size);
}
