# Fault injection over real processes (tests/fault/): short by default; EVFUSE_FAULT_LONG=1 for
# the long campaign (see each test's header).
evfuse_add_test(test_stalled_consumer SOURCES test_stalled_consumer.cpp
                LIBS evfuse_core evfuse_dds evfuse_wire evfuse_event_frames_core
                     nlohmann_json::nlohmann_json
                LABELS integration TIMEOUT 3600)
add_dependencies(test_stalled_consumer evfuse-event_driver evfuse-event_frames)
evfuse_add_test(test_fault_matrix SOURCES test_fault_matrix.cpp
                LIBS evfuse_core evfuse_dds evfuse_wire nlohmann_json::nlohmann_json
                LABELS integration TIMEOUT 7200)
add_dependencies(test_fault_matrix evfuse-event_driver evfuse-event_frames evfuse-calibration
                 evfuse-rgb_capture evfuse-motion evfuse-detector evfuse-health_monitor
                 evfuse-recorder)
evfuse_add_test(test_soak SOURCES test_soak.cpp
                LIBS evfuse_core evfuse_dds evfuse_wire nlohmann_json::nlohmann_json
                LABELS integration TIMEOUT 3600)
add_dependencies(test_soak evfuse-event_driver evfuse-event_frames evfuse-calibration
                 evfuse-rgb_capture evfuse-motion evfuse-health_monitor)
# Every service of a running pipeline SIGKILLed in turn, reported stale by the health monitor and
# restarted (as systemd would) while the others keep running.
evfuse_add_test(test_kill_each SOURCES test_kill_each.cpp
                LIBS evfuse_core evfuse_dds nlohmann_json::nlohmann_json LABELS integration
                TIMEOUT 600)
add_dependencies(test_kill_each evfuse-event_driver evfuse-event_frames evfuse-calibration
                 evfuse-rgb_capture evfuse-motion evfuse-detector evfuse-health_monitor
                 evfuse-blend evfuse-fusion evfuse-recorder)
