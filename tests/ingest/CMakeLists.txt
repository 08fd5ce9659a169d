catenary_test(ingest_tests
  SOURCES
    channel_buffer_test.cc
    health_test.cc
    topic_map_test.cc
    payload_decoder_test.cc
    bad_payloads_test.cc
    recorded_log_test.cc
    message_ingest_test.cc
  LIBS catenary::ingest catenary::ingest_json)
