evfuse_add_service(event_driver SOURCES main.cpp application.cpp params.cpp
                   LIBS evfuse_io evfuse_events)
find_package(MetavisionHAL QUIET)
if(MetavisionHAL_FOUND)
  message(STATUS "evfuse: Metavision HAL found, but live cameras are not wired in this version")
else()
  message(STATUS "evfuse: OpenEB / Metavision HAL not found: event_driver replays files only "
                 "(live Prophesee cameras need OpenEB)")
endif()
