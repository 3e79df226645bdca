evfuse_add_service(calibration SOURCES main.cpp application.cpp params.cpp conversion.cpp
                   drift.cpp time_map.cpp LIBS evfuse_calib opencv_imgproc)
