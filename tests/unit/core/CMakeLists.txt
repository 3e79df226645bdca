evfuse_add_test(test_core SOURCES test_time.cpp test_frame_clock.cpp test_time_map.cpp test_subprocess.cpp
                test_thread_priority.cpp
                LIBS evfuse_core)
