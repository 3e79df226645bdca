# @brief evfuse_io: event file decoders (Prophesee RAW EVT 2.0/2.1/3.0, DAT, text), header
# parsing, EventFileReader/inspect() and the EVT 3.0 encoder. Pure C++: evfuse_core + std only.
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
  src/event_source.cpp)
target_link_libraries(evfuse_io PUBLIC evfuse_core)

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
