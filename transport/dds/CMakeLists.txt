# @brief The transport: the only library that includes Fast DDS. Not a pure common library:
# common/* must never link it (see evfuse_check_layers()).
add_library(evfuse_dds src/participant.cpp src/shm_cleanup.cpp src/waitset.cpp
            src/datasharing_failure.cpp)
add_library(evfuse::dds ALIAS evfuse_dds)
target_include_directories(evfuse_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(evfuse_dds PUBLIC evfuse_core evfuse_msgs fastrtps fastcdr)
evfuse_warnings(evfuse_dds)

add_library(evfuse_dds_bench src/bench.cpp)
target_link_libraries(evfuse_dds_bench PUBLIC evfuse_dds nlohmann_json::nlohmann_json)
evfuse_warnings(evfuse_dds_bench)
