# Ingestion core: topics -> channels, event-time buffers, sensor health. No I/O, no clock,
# no JSON.
add_library(catenary_ingest
  channel.cc
  channel_buffer.cc
  health.cc
  ingestor.cc
  rejection.cc
  topic_map.cc)
add_library(catenary::ingest ALIAS catenary_ingest)
target_include_directories(catenary_ingest PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_ingest PRIVATE catenary_warnings)
target_compile_features(catenary_ingest PUBLIC cxx_std_20)

# The edge: payload decoding and recorded logs (the only code that knows payload shapes).
add_library(catenary_ingest_json
  message_ingest.cc
  payload_decoder.cc
  payload_encoder.cc
  recorded_log.cc
  text_scan.cc)
add_library(catenary::ingest_json ALIAS catenary_ingest_json)
target_include_directories(catenary_ingest_json PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_ingest_json
  PUBLIC catenary::ingest catenary::json nlohmann_json::nlohmann_json
  PRIVATE catenary_warnings)
