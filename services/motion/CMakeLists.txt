evfuse_add_service(motion SOURCES main.cpp application.cpp params.cpp
                   LIBS evfuse_vision nlohmann_json::nlohmann_json)
