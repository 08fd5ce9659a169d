# The wire format, the only code that knows topic names and payload shapes: topics made from
# the prefix, the sensor payload decoder and encoder, the recorded-log format, the JSON of
# every published payload and the command protocol (docs/interface.md). It encodes and
# decodes; it decides nothing, and holds no socket, file or clock. Payloads and log lines are
# decoded by simdjson first and by nlohmann-json when that declines (detail/decode_paths.h).
add_library(catenary_wire
  alarm_payloads.cc
  command.cc
  estimate_payloads.cc
  forecast_payload.cc
  json_writer.cc
  message_ingest.cc
  origin.cc
  payload_decoder.cc
  payload_encoder.cc
  prediction_payloads.cc
  recorded_log.cc
  text_scan.cc
  topic_map.cc
  topics.cc)
add_library(catenary::wire ALIAS catenary_wire)
target_include_directories(catenary_wire PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_wire
  PUBLIC catenary::ingest catenary::estimate catenary::alarm catenary::model catenary::json nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt simdjson::simdjson catenary_warnings)
