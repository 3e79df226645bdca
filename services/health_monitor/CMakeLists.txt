evfuse_add_service(health_monitor SOURCES main.cpp application.cpp params.cpp status_json.cpp
                   LIBS nlohmann_json::nlohmann_json)
