# @brief evfuse_io: event file decoders (Prophesee RAW EVT 2.0/2.1/3.0, DAT, text), header
# parsing, EventFileReader/inspect(), the EVT 3.0 encoder and OpenLABEL 2D labels (reader and
# writer) and MCAP files (writer, reader, recovery). Pure C++: evfuse_core, std, nlohmann_json
# and libzstd (private).
evfuse_add_common_library(evfuse_io
  src/format.cpp
  src/header.cpp
  src/decoder.cpp
  src/evt2_decoder.cpp
  src/evt3_decoder.cpp
  src/dat_decoder.cpp
  src/text_decoder.cpp
  src/evt3_encoder.cpp
  src/reader.cpp
  src/event_source.cpp
  src/openlabel.cpp
  src/yolo.cpp
  src/mcap_writer.cpp
  src/mcap_reader.cpp
  src/mcap_recover.cpp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET GLOBAL libzstd)
target_link_libraries(evfuse_io PUBLIC evfuse_core PRIVATE nlohmann_json::nlohmann_json
                      PkgConfig::ZSTD)

# Decode-throughput benchmark (not a test): build target bench_io_decode.
if(EVFUSE_BUILD_TESTS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(bench_io_decode bench/bench_decode.cpp)
    target_link_libraries(bench_io_decode PRIVATE evfuse_io benchmark::benchmark)
    target_compile_definitions(bench_io_decode PRIVATE
      EVFUSE_SHARED_DATA_DIR="${EVFUSE_SHARED_DATA_DIR}")
    evfuse_warnings(bench_io_decode)
  endif()
endif()
