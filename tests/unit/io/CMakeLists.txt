evfuse_add_test(test_io
  SOURCES test_golden.cpp test_decoders.cpp test_header.cpp test_encoder.cpp test_reader.cpp test_regressions.cpp
          test_event_source.cpp
  LIBS evfuse_io)

# OpenLABEL reader/writer.
target_sources(test_io PRIVATE test_openlabel.cpp test_yolo.cpp)
target_link_libraries(test_io PRIVATE nlohmann_json::nlohmann_json)

# MCAP writer/reader/recover (tests are named mcap.*: ctest -R mcap).
evfuse_add_test(test_mcap SOURCES test_mcap.cpp LIBS evfuse_io TIMEOUT 60)
