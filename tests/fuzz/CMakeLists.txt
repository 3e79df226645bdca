# @brief libFuzzer targets for evfuse_io (one per decoder, the header parser, the EVT3
# encoder round trip and the MCAP reader/recover). Needs clang; build and run with
# tests/fuzz/run.sh DURATION_S.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(STATUS "evfuse: fuzzers need clang (-DCMAKE_CXX_COMPILER=clang++); tests/fuzz skipped")
  return()
endif()
if(NOT TARGET evfuse_io)
  message(STATUS "evfuse: evfuse_io not built; tests/fuzz skipped")
  return()
endif()

set(EVFUSE_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g)

# An instrumented copy of evfuse_io (coverage feedback + sanitizers inside the decoders).
get_target_property(_io_sources evfuse_io SOURCES)
get_target_property(_io_dir evfuse_io SOURCE_DIR)
list(TRANSFORM _io_sources PREPEND ${_io_dir}/)
add_library(evfuse_io_fuzz STATIC ${_io_sources})
target_include_directories(evfuse_io_fuzz PUBLIC ${_io_dir}/include)
target_link_libraries(evfuse_io_fuzz PUBLIC evfuse_core PkgConfig::ZSTD)
target_compile_options(evfuse_io_fuzz PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                       -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
evfuse_warnings(evfuse_io_fuzz)

set(EVFUSE_FUZZERS "")
foreach(name evt2 evt21 evt3 dat text header evt3_roundtrip openlabel mcap yolo)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE evfuse_io_fuzz)
  target_compile_options(fuzz_${name} PRIVATE ${EVFUSE_FUZZ_FLAGS})
  target_link_options(fuzz_${name} PRIVATE ${EVFUSE_FUZZ_FLAGS})
  evfuse_warnings(fuzz_${name})
  list(APPEND EVFUSE_FUZZERS fuzz_${name})
endforeach()
add_custom_target(fuzzers DEPENDS ${EVFUSE_FUZZERS})
