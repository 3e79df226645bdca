evfuse_add_service(health_monitor SOURCES main.cpp application.cpp params.cpp conversion.cpp
                   LIBS nlohmann_json::nlohmann_json)
