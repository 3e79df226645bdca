# Service params and cores (no DDS), compiled from the service folders. Skipped under
# EVFUSE_COMMON_ONLY: the motion params need the generated IDL constants.
evfuse_add_test(test_motion_service_params
  SOURCES test_motion_params.cpp ${EVFUSE_SOURCE_ROOT}/services/motion/params.cpp
  LIBS evfuse_vision evfuse_wire)
target_include_directories(test_motion_service_params PRIVATE ${EVFUSE_SOURCE_ROOT}/services/motion)

if(TARGET evfuse_rgb_camera)
  evfuse_add_test(test_rgb_capture_params
    SOURCES test_rgb_capture_params.cpp ${EVFUSE_SOURCE_ROOT}/services/rgb_capture/params.cpp
    LIBS evfuse_rgb_camera evfuse_config)
endif()

evfuse_add_test(test_calibration_service_params
  SOURCES test_calibration_params.cpp ${EVFUSE_SOURCE_ROOT}/services/calibration/params.cpp
  LIBS evfuse_calibration_core)
target_include_directories(test_calibration_service_params PRIVATE
                           ${EVFUSE_SOURCE_ROOT}/services/calibration)

evfuse_add_test(test_calibration_core SOURCES test_calibration_core.cpp
                LIBS evfuse_calibration_core)

evfuse_add_test(test_event_frames_core SOURCES test_event_frames_core.cpp
                LIBS evfuse_event_frames_core)

evfuse_add_test(test_event_driver_params
  SOURCES test_event_driver_params.cpp ${EVFUSE_SOURCE_ROOT}/services/event_driver/params.cpp
  LIBS evfuse_io evfuse_events evfuse_config)
target_include_directories(test_event_driver_params PRIVATE
                           ${EVFUSE_SOURCE_ROOT}/services/event_driver)

if(TARGET evfuse_detector_core)
  evfuse_add_test(test_detector_core SOURCES test_detector_core.cpp LIBS evfuse_detector_core)
  evfuse_add_test(test_detector_params SOURCES test_detector_params.cpp
                  LIBS evfuse_detector_core)
endif()

if(TARGET evfuse_blend_core)
  evfuse_add_test(test_blend_service_params SOURCES test_blend_params.cpp LIBS evfuse_blend_core)
  evfuse_add_test(test_blend_service_core SOURCES test_blend_core.cpp LIBS evfuse_blend_core)
endif()
if(TARGET evfuse_fusion_service_core)
  evfuse_add_test(test_fusion_service_params SOURCES test_fusion_params.cpp
                  LIBS evfuse_fusion_service_core)
  evfuse_add_test(test_fusion_service_node SOURCES test_fusion_node.cpp
                  LIBS evfuse_fusion_service_core)
endif()
evfuse_add_test(test_recorder_core SOURCES test_recorder_core.cpp LIBS evfuse_recorder_core)
