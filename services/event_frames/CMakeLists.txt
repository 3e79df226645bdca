# @brief The service's testable core (no DDS): params and the frame builder.
add_library(evfuse_event_frames_core STATIC params.cpp frame_builder.cpp)
target_include_directories(evfuse_event_frames_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(evfuse_event_frames_core PUBLIC evfuse_events evfuse_geometry evfuse_config evfuse_core)
evfuse_warnings(evfuse_event_frames_core)

evfuse_add_service(event_frames SOURCES main.cpp application.cpp
                   LIBS evfuse_event_frames_core nlohmann_json::nlohmann_json)
