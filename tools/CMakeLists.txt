add_executable(evfuse evfuse/main.cpp evfuse/cmd_bench.cpp evfuse/cmd_inspect.cpp
               evfuse/cmd_bench_events.cpp evfuse/cmd_intrinsics.cpp)
target_link_libraries(evfuse PRIVATE evfuse_dds_bench evfuse_io evfuse_events evfuse_vision CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(evfuse PRIVATE
  EVFUSE_VERSION="${PROJECT_VERSION}"
  EVFUSE_SHARED_DATA="${EVFUSE_SHARED_DATA_DIR}"
  EVFUSE_SOURCE_PROFILES="${EVFUSE_SOURCE_ROOT}/deploy/dds/evfuse_profiles.xml"
  EVFUSE_INSTALLED_PROFILES="${CMAKE_INSTALL_FULL_SYSCONFDIR}/evfuse/dds/evfuse_profiles.xml")
evfuse_warnings(evfuse)
install(TARGETS evfuse RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# evfuse bench motion: reads the motion: section of deploy/config/motion.yaml by default.
target_sources(evfuse PRIVATE evfuse/cmd_bench_motion.cpp)
target_compile_definitions(evfuse PRIVATE
  EVFUSE_SOURCE_CONFIG_DIR="${EVFUSE_SOURCE_ROOT}/deploy/config"
  EVFUSE_INSTALLED_CONFIG_DIR="${CMAKE_INSTALL_FULL_SYSCONFDIR}/evfuse/config")
target_link_libraries(evfuse PRIVATE opencv_imgproc opencv_videoio)

# evfuse simulate (common/sim).
target_sources(evfuse PRIVATE evfuse/cmd_simulate.cpp)
target_link_libraries(evfuse PRIVATE evfuse_sim)

# evfuse calibrate and evfuse bench calibrate (common/calib).
target_sources(evfuse PRIVATE evfuse/cmd_calibrate.cpp evfuse/cmd_bench_calibrate.cpp
               evfuse/calibrate_run.cpp)
target_link_libraries(evfuse PRIVATE evfuse_calib opencv_imgcodecs)

# evfuse eval and evfuse bench eval (common/eval; plots with common/vision).
target_sources(evfuse PRIVATE evfuse/cmd_eval.cpp)
target_link_libraries(evfuse PRIVATE evfuse_eval)
