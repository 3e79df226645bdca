# @brief The recorder's core (no DDS, no IDL types: RecorderCore, Params), shared by the service,
# `evfuse record` and the unit tests; the DDS side (application.cpp) is a library too, so that
# `evfuse record` runs the very same code in-process.
add_library(evfuse_recorder_core STATIC params.cpp recorder_core.cpp)
# Included as "recorder/params.hpp", "recorder/recorder_core.hpp".
target_include_directories(evfuse_recorder_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(evfuse_recorder_core PUBLIC evfuse_io evfuse_config evfuse_core Threads::Threads)
evfuse_warnings(evfuse_recorder_core)

add_library(evfuse_recorder_app STATIC application.cpp preflight.cpp)
target_link_libraries(evfuse_recorder_app PUBLIC evfuse_recorder_core evfuse_service_runtime
                      nlohmann_json::nlohmann_json)
evfuse_warnings(evfuse_recorder_app)

evfuse_add_service(recorder SOURCES main.cpp LIBS evfuse_recorder_app)
