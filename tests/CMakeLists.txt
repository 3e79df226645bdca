find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
include(GoogleTest)

# @brief evfuse_add_test(NAME SOURCES ... LIBS ... [LABELS ...] [TIMEOUT s]) — one gtest
# executable; every test in it is bounded by TIMEOUT (default 120 s).
function(evfuse_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    EVFUSE_SHARED_DATA_DIR="${EVFUSE_SHARED_DATA_DIR}"
    EVFUSE_SOURCE_DIR="${EVFUSE_SOURCE_ROOT}"
    EVFUSE_BINARY_DIR="${CMAKE_BINARY_DIR}")
  evfuse_warnings(${name})
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if(T_LABELS STREQUAL "integration")
    # Multi-process runs compete for the 2 cores: run them one at a time, bounded.
    gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" RUN_SERIAL TRUE TIMEOUT ${T_TIMEOUT}
                         DISCOVERY_TIMEOUT 60)
  else()
    gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

file(GLOB unit_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/unit/*)
foreach(dir IN LISTS unit_dirs)
  if(EXISTS ${dir}/CMakeLists.txt)
    get_filename_component(module ${dir} NAME)
    if(module IN_LIST EVFUSE_SKIP_MODULES)
      continue()
    endif()
    if(EVFUSE_COMMON_ONLY AND module MATCHES "^(transport|msgs|runtime|services|wire|tools)$")
      continue()
    endif()
    add_subdirectory(${dir})
  endif()
endforeach()

if(NOT EVFUSE_COMMON_ONLY)
  add_subdirectory(integration)
  add_subdirectory(fault)
  add_subdirectory(packaging)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(EVFUSE_BUILD_FUZZERS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()

add_test(NAME lint.include_layering
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lint/check_includes.sh ${EVFUSE_SOURCE_ROOT})
add_test(NAME lint.clang_format
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lint/check_format.sh ${EVFUSE_SOURCE_ROOT})
add_test(NAME lint.deploy_files
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lint/check_deploy.sh ${EVFUSE_SOURCE_ROOT})
set_tests_properties(lint.include_layering lint.clang_format lint.deploy_files PROPERTIES LABELS lint)
if(NOT EVFUSE_COMMON_ONLY)
  add_test(NAME lint.fastddsgen_serialised
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/lint/check_idl_pool.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(lint.fastddsgen_serialised PROPERTIES LABELS lint)
endif()
add_test(NAME lint.cmake_layering_rejects_violation
         COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/lint/layering_violation
                 -B ${CMAKE_CURRENT_BINARY_DIR}/layering_violation -DEVFUSE_ROOT=${EVFUSE_SOURCE_ROOT})
set_tests_properties(lint.cmake_layering_rejects_violation PROPERTIES LABELS lint
  PASS_REGULAR_EXPRESSION "Layering violation: common library 'pure_looking' reaches 'evfuse_dds'")
