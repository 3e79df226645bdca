# Services: thin adapters (YAML -> Params -> a unit-tested core -> topic). Algorithms live in
# common/; the IDL types are read and written only in wire/.

# @brief evfuse_wire: the one home of IDL <-> domain conversions and sequence tracking.
add_library(evfuse_wire wire/src/header.cpp wire/src/event_packet.cpp wire/src/image.cpp
            wire/src/extrinsic.cpp wire/src/detections.cpp wire/src/health.cpp
            wire/src/sequence.cpp wire/src/cdr.cpp)
target_include_directories(evfuse_wire PUBLIC wire/include)
target_link_libraries(evfuse_wire PUBLIC evfuse_core evfuse_geometry evfuse_events evfuse_msgs opencv_core
                      PRIVATE opencv_imgproc evfuse_idl_text)
evfuse_warnings(evfuse_wire)

add_library(evfuse_service_runtime runtime/src/args.cpp runtime/src/stop.cpp runtime/src/health.cpp
            runtime/src/report.cpp runtime/src/runtime.cpp
            runtime/src/instance_lock.cpp)
target_include_directories(evfuse_service_runtime PUBLIC runtime/include)
target_link_libraries(evfuse_service_runtime PUBLIC evfuse_config evfuse_dds evfuse_wire
                      spdlog::spdlog CLI11::CLI11 nlohmann_json::nlohmann_json
                      PRIVATE PkgConfig::SYSTEMD)
target_compile_definitions(evfuse_service_runtime PRIVATE EVFUSE_VERSION="${PROJECT_VERSION}")
evfuse_warnings(evfuse_service_runtime)

# @brief evfuse_add_service(NAME SOURCES... [LIBS ...]): executable evfuse-NAME.
function(evfuse_add_service name)
  cmake_parse_arguments(S "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(evfuse-${name} ${S_SOURCES})
  target_link_libraries(evfuse-${name} PRIVATE evfuse_service_runtime ${S_LIBS})
  evfuse_warnings(evfuse-${name})
  install(TARGETS evfuse-${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

file(GLOB service_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS service_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
