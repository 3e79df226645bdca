evfuse_add_service(event_frames SOURCES main.cpp application.cpp params.cpp conversion.cpp
                   LIBS evfuse_events nlohmann_json::nlohmann_json)
