# services/wire: IDL <-> domain conversions and sequence tracking (needs the generated types).
evfuse_add_test(test_wire SOURCES test_image.cpp test_sequence.cpp test_conversions.cpp test_cdr.cpp
                LIBS evfuse_wire evfuse_core opencv_imgproc)
