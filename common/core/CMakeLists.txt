evfuse_add_common_library(evfuse_core src/time.cpp src/checksum.cpp src/subprocess.cpp src/stats.cpp
                          src/thread_priority.cpp
                          src/frame_id.cpp src/clock_offset.cpp src/time_map.cpp src/atomic_file.cpp)
target_link_libraries(evfuse_core PUBLIC Threads::Threads)
