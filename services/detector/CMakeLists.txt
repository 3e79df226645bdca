# The detector needs common/detect (left out with EVFUSE_SKIP_MODULES=detect).
if(NOT TARGET evfuse_detect)
  return()
endif()

# @brief The detector's core (no DDS, no IDL types): params and DetectorCore, shared by the
# service, `evfuse detect` and the unit tests.
add_library(evfuse_detector_core STATIC params.cpp detector_core.cpp)
# Included as "detector/params.hpp", "detector/detector_core.hpp" (tools also include other
# services' params.hpp).
target_include_directories(evfuse_detector_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(evfuse_detector_core PUBLIC evfuse_detect evfuse_config evfuse_core)
evfuse_warnings(evfuse_detector_core)

evfuse_add_service(detector SOURCES main.cpp application.cpp preflight.cpp
                   LIBS evfuse_detector_core nlohmann_json::nlohmann_json)
