# Bounded multi-process runs over real Fast DDS. Each test starts the real binaries.
# evfuse_add_integration_test(NAME [TIMEOUT s] service targets ...)
function(evfuse_add_integration_test name)
  cmake_parse_arguments(I "" "TIMEOUT" "" ${ARGN})
  if(NOT I_TIMEOUT)
    set(I_TIMEOUT 120)
  endif()
  evfuse_add_test(${name} SOURCES ${name}.cpp LIBS evfuse_core nlohmann_json::nlohmann_json
                  LABELS integration TIMEOUT ${I_TIMEOUT})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_dependencies(${name} evfuse ${I_UNPARSED_ARGUMENTS})
endfunction()

evfuse_add_integration_test(test_dds_frames)
evfuse_add_integration_test(test_service_lifecycle evfuse-health_monitor)
evfuse_add_integration_test(test_config_errors evfuse-health_monitor)

evfuse_add_integration_test(test_event_pipeline evfuse-event_driver evfuse-event_frames)
target_link_libraries(test_event_pipeline PRIVATE evfuse_dds evfuse_events evfuse_io)
evfuse_add_integration_test(test_discovery_server evfuse-health_monitor)
evfuse_add_integration_test(test_cli evfuse-health_monitor evfuse-event_driver evfuse-event_frames)

if(TARGET evfuse-rgb_capture)
  evfuse_add_integration_test(test_rgb_capture evfuse-rgb_capture)
  target_link_libraries(test_rgb_capture PRIVATE evfuse_dds evfuse_vision PkgConfig::ARAVIS opencv_imgproc
                        opencv_imgcodecs opencv_videoio)
endif()
evfuse_add_integration_test(test_motion_service evfuse-motion)
target_link_libraries(test_motion_service PRIVATE evfuse_dds evfuse_vision opencv_imgproc
                      opencv_imgcodecs opencv_videoio)
evfuse_add_integration_test(test_simulate)
evfuse_add_integration_test(test_calibrate)
evfuse_add_integration_test(test_eval_cli)
target_link_libraries(test_eval_cli PRIVATE opencv_imgcodecs)
# Two recordings replayed at a quarter of real time, two calibrations: about a minute idle.
evfuse_add_integration_test(test_calibration_service TIMEOUT 300 evfuse-calibration
                            evfuse-rgb_capture evfuse-event_driver)
target_link_libraries(test_calibration_service PRIVATE evfuse_dds yaml-cpp)
# event_driver killed and restarted under event_frames and calibration: a restart, not an underflow.
evfuse_add_integration_test(test_driver_restart TIMEOUT 180 evfuse-event_driver
                            evfuse-event_frames evfuse-calibration)
target_link_libraries(test_driver_restart PRIVATE evfuse_dds evfuse_wire)
# evfuse detect / bench detect with ONNX graphs generated at test time (tools/make_bench_graph.py).
evfuse_add_integration_test(test_detect_cli TIMEOUT 300)
target_link_libraries(test_detect_cli PRIVATE evfuse_io opencv_imgcodecs opencv_imgproc
                      opencv_videoio)
# evfuse-detector fed by evfuse-rgb_capture replaying a simulated recording at 25 fps.
if(TARGET evfuse-detector AND TARGET evfuse-rgb_capture)
  evfuse_add_integration_test(test_detector_service TIMEOUT 400 evfuse-detector
                              evfuse-rgb_capture)
  target_link_libraries(test_detector_service PRIVATE evfuse_dds evfuse_wire evfuse_io
                        evfuse_detect opencv_imgcodecs)
endif()
# The shipped demo models on a held-out simulator frame, and `evfuse frames`.
evfuse_add_integration_test(test_shipped_models TIMEOUT 180)
target_link_libraries(test_shipped_models PRIVATE evfuse_detect evfuse_events evfuse_io evfuse_calib
                      opencv_imgcodecs)
# Early Fusion: evfuse-blend fed RGB images and event frames by this test, blends compared with
# fusion::Blender.
if(TARGET evfuse-blend)
  evfuse_add_integration_test(test_blend_service TIMEOUT 120 evfuse-blend)
  target_link_libraries(test_blend_service PRIVATE evfuse_dds evfuse_wire evfuse_fusion
                        evfuse_config)
endif()
# evfuse fuse / motion / viz / bench fusion on OpenLABEL files and frames written by the test.
# evfuse label on a simulated recording with the shipped rgb model (tests/integration/test_label_cli).
evfuse_add_integration_test(test_label_cli TIMEOUT 600)
target_link_libraries(test_label_cli PRIVATE evfuse_io opencv_imgcodecs opencv_core)
if(TARGET evfuse-rgb_capture AND TARGET evfuse-event_driver)
  add_dependencies(test_label_cli evfuse-rgb_capture evfuse-event_driver)
  target_compile_definitions(test_label_cli PRIVATE EVFUSE_HAVE_REPLAY_SERVICES=1)
endif()
evfuse_add_integration_test(test_fuse_cli)
target_link_libraries(test_fuse_cli PRIVATE evfuse_io opencv_imgcodecs opencv_imgproc opencv_videoio)
# Late fusion: evfuse-fusion fed by detections_replayer (a DDS peer process publishing OpenLABEL
# detections and masks like the detectors and the motion service, or observing the fused objects),
# compared with `evfuse fuse` and fusion::FusionCore.
if(TARGET evfuse-fusion)
  add_executable(detections_replayer detections_replayer.cpp)
  target_link_libraries(detections_replayer PRIVATE evfuse_dds evfuse_wire evfuse_io evfuse_detect
                        CLI11::CLI11 nlohmann_json::nlohmann_json opencv_imgcodecs)
  evfuse_warnings(detections_replayer)
  evfuse_add_integration_test(test_fusion_service TIMEOUT 180 evfuse-fusion detections_replayer)
  target_link_libraries(test_fusion_service PRIVATE evfuse_fusion evfuse_config evfuse_io
                        evfuse_detect opencv_imgcodecs opencv_imgproc)
endif()
# Record / replay / export / listen: sample_publisher (a DDS peer publishing every evfuse type),
# evfuse record, evfuse-recorder, evfuse replay, evfuse mcap, evfuse listen, and the independent
# npm readers of tests/mcap_check (installed by deploy/run-tests.sh with npm ci).
add_executable(sample_publisher sample_publisher.cpp)
target_link_libraries(sample_publisher PRIVATE evfuse_dds evfuse_wire CLI11::CLI11
                      nlohmann_json::nlohmann_json)
evfuse_warnings(sample_publisher)
evfuse_add_integration_test(test_record_replay TIMEOUT 300 evfuse-recorder sample_publisher)
target_link_libraries(test_record_replay PRIVATE evfuse_io)
