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

# evfuse frames: the event_frames service's frames offline (its testable core).
target_sources(evfuse PRIVATE evfuse/cmd_frames.cpp evfuse/frames_at_stamps.cpp)
target_link_libraries(evfuse PRIVATE evfuse_event_frames_core)

# evfuse detect and evfuse bench detect: the detector service's core (common/detect). The bench's
# YOLOv7-tiny-shaped graph (random weights) is generated when /usr/bin/python3 has onnx + numpy.
target_sources(evfuse PRIVATE evfuse/cmd_detect.cpp evfuse/cmd_bench_detect.cpp)
target_link_libraries(evfuse PRIVATE evfuse_detector_core)
set(EVFUSE_BENCH_GRAPH ${CMAKE_CURRENT_BINARY_DIR}/bench_models/yolov7_tiny_shaped.onnx)
execute_process(COMMAND /usr/bin/python3 -c "import onnx, numpy" RESULT_VARIABLE onnx_check
                OUTPUT_QUIET ERROR_QUIET)
if(onnx_check EQUAL 0)
  add_custom_command(
    OUTPUT ${EVFUSE_BENCH_GRAPH}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/bench_models
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/make_bench_graph.py ${EVFUSE_BENCH_GRAPH}
            --layout yolov7_tiny --size 640 640 --classes 80
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/make_bench_graph.py
    COMMENT "YOLOv7-tiny-shaped ONNX graph for evfuse bench detect")
  add_custom_target(evfuse_bench_graph ALL DEPENDS ${EVFUSE_BENCH_GRAPH})
  add_dependencies(evfuse evfuse_bench_graph)
  target_compile_definitions(evfuse PRIVATE EVFUSE_BENCH_GRAPH="${EVFUSE_BENCH_GRAPH}"
                             EVFUSE_BENCH_GRAPH_SKIPPED="")
else()
  target_compile_definitions(evfuse PRIVATE EVFUSE_BENCH_GRAPH=""
    EVFUSE_BENCH_GRAPH_SKIPPED="skipped: /usr/bin/python3 has no onnx/numpy at configure time")
endif()
target_compile_definitions(evfuse PRIVATE
  EVFUSE_SOURCE_MODELS_DIR="${EVFUSE_SOURCE_ROOT}/deploy/models")

# evfuse fuse, motion, viz and bench fusion: the fusion service's core (common/fusion) offline,
# the motion service's masks of a frame folder, the fused objects drawn, SLF/STLF timings.
target_sources(evfuse PRIVATE evfuse/cmd_fuse.cpp evfuse/cmd_motion.cpp evfuse/cmd_viz.cpp
               evfuse/cmd_bench_fusion.cpp evfuse/cmd_blend.cpp)
target_link_libraries(evfuse PRIVATE evfuse_fusion evfuse_match)

# evfuse label: the dataset tooling (common/dataset) over the detector, motion, event_frames and
# blend stages.
target_sources(evfuse PRIVATE evfuse/cmd_label.cpp)
target_link_libraries(evfuse PRIVATE evfuse_dataset)

# evfuse record, replay, mcap info|export|recover and listen: the recorder service's code
# (services/recorder) and services/playback.
target_sources(evfuse PRIVATE evfuse/cmd_record.cpp evfuse/cmd_replay.cpp evfuse/cmd_mcap.cpp
               evfuse/cmd_listen.cpp)
target_link_libraries(evfuse PRIVATE evfuse_recorder_app evfuse_playback)
