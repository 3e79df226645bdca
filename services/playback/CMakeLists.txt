# @brief evfuse_playback: what reads recordings and consumes topics outside the services —
# replay (MCAP -> DDS), export (MCAP -> PNG / EVT 3.0 / OpenLABEL / JSON lines) and the traffic
# control center's listener. Used by the `evfuse` command line (replay, mcap export, listen).
add_library(evfuse_playback STATIC replayer.cpp export.cpp listener.cpp records.cpp)
# Included as "playback/replayer.hpp", "playback/export.hpp", "playback/listener.hpp".
target_include_directories(evfuse_playback PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(evfuse_playback PUBLIC evfuse_io evfuse_wire evfuse_dds evfuse_detect
                      PRIVATE nlohmann_json::nlohmann_json opencv_imgcodecs)
evfuse_warnings(evfuse_playback)
