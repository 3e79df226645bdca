# @brief evfuse_events: pure event-stream processing (filters, accumulation into frames, alignment
# into the RGB geometry). No transport, no camera SDK.
evfuse_add_common_library(evfuse_events
  src/spatiotemporal_filter.cpp
  src/background_activity_filter.cpp
  src/refractory_filter.cpp
  src/anti_flicker_filter.cpp
  src/roi_filter.cpp
  src/accumulator.cpp
  src/alignment.cpp
  src/packetizer.cpp
  src/filter_chain.cpp
  src/config.cpp
  src/time_guard.cpp)
target_link_libraries(evfuse_events
  PUBLIC evfuse_core evfuse_config opencv_core
  PRIVATE evfuse_geometry opencv_imgproc opencv_calib3d)
target_include_directories(evfuse_events SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

if(EVFUSE_BUILD_TESTS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(bench_events_algos bench/bench_events.cpp)
    target_link_libraries(bench_events_algos PRIVATE evfuse_events benchmark::benchmark)
    evfuse_warnings(bench_events_algos)
  endif()
endif()
