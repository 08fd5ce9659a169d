catenary_test(wire_tests
  SOURCES
    alarm_payloads_test.cc
    bad_payloads_test.cc
    decode_paths_test.cc
    forecast_payload_test.cc
    estimate_payloads_test.cc
    health_payload_test.cc
    message_ingest_test.cc
    origin_test.cc
    payload_decoder_test.cc
    recorded_log_test.cc
    topic_map_test.cc
    topics_test.cc
  LIBS catenary::ingest catenary::wire catenary::alarm fmt::fmt)
