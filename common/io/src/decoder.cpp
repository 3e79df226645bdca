#include "evfuse/io/decoder.hpp"

#include "evfuse/io/dat_decoder.hpp"
#include "evfuse/io/evt21_decoder.hpp"
#include "evfuse/io/evt2_decoder.hpp"
#include "evfuse/io/evt3_decoder.hpp"
#include "evfuse/io/text_decoder.hpp"

namespace evfuse::io {

std::unique_ptr<Decoder> make_decoder(Format format, SensorSize geometry) {
  switch (format) {
    case Format::kEvt2:
      return std::make_unique<Evt2Decoder>(geometry);
    case Format::kEvt21:
      return std::make_unique<Evt21Decoder>(geometry);
    case Format::kEvt3:
      return std::make_unique<Evt3Decoder>(geometry);
    case Format::kDat:
      return std::make_unique<DatDecoder>(geometry);
    case Format::kText:
      return std::make_unique<TextDecoder>(geometry);
    case Format::kUnknown:
      break;
  }
  return nullptr;
}

}  // namespace evfuse::io
