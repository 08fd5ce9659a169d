catenary_test(ingest_tests
  SOURCES
    channel_buffer_test.cc
    health_test.cc
  LIBS catenary::ingest)
