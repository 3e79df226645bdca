cmake_minimum_required(VERSION 3.25)
project(evfuse VERSION 0.1.0 DESCRIPTION "Event + RGB camera calibration and fusion over Fast DDS"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

find_program(EVFUSE_CCACHE ccache)
if(EVFUSE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${EVFUSE_CCACHE})
endif()

option(EVFUSE_WERROR "Treat compiler warnings as errors" OFF)
option(EVFUSE_BUILD_TESTS "Build unit, integration and benchmark targets" ON)
option(EVFUSE_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(EVFUSE_COMMON_ONLY "Build only the pure libraries of common/ and their tests (no DDS)" OFF)

include(GNUInstallDirs)
include(common/cmake/evfuse_layers.cmake)

find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio video calib3d features2d dnn)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
if(NOT EVFUSE_COMMON_ONLY)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps 2.9 REQUIRED)
  find_package(spdlog REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
endif()

set(EVFUSE_SOURCE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
set(EVFUSE_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data"
    CACHE PATH "Golden test data (read-only)")

add_subdirectory(common)
if(NOT EVFUSE_COMMON_ONLY)
  add_subdirectory(idl)
  add_subdirectory(transport/dds)
  add_subdirectory(services)
  add_subdirectory(tools)
endif()
if(EVFUSE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Install layout (/usr/bin, /etc/evfuse, /usr/share/evfuse/models, systemd units, sysusers.d) and
# the Debian package (cpack -G DEB); see deploy/packaging/.
if(NOT EVFUSE_COMMON_ONLY)
  include(deploy/packaging/install.cmake)
  include(deploy/packaging/cpack.cmake)
endif()

evfuse_check_layers()
