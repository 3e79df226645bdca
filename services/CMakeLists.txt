# Services: thin adapters (YAML -> Params -> algorithm -> topic). Algorithms live in common/.
add_library(evfuse_service_runtime runtime/src/args.cpp runtime/src/stop.cpp runtime/src/health.cpp
            runtime/src/health_msg.cpp runtime/src/runtime.cpp)
target_include_directories(evfuse_service_runtime PUBLIC runtime/include)
target_link_libraries(evfuse_service_runtime PUBLIC evfuse_config evfuse_dds spdlog::spdlog
                      CLI11::CLI11 PRIVATE PkgConfig::SYSTEMD)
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
