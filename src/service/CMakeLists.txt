# The service: configuration, the monitoring pipeline and predictions (no I/O in these), then
# the daemon that wires them to MQTT, files and systemd.
add_library(catenary_service
  daemon_config.cc
  monitor.cc
  prediction.cc
  predictor.cc
  replay.cc)
add_library(catenary::service ALIAS catenary_service)
target_include_directories(catenary_service PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_service
  PUBLIC catenary::model catenary::config catenary::estimate catenary::ingest catenary::ingest_json
         catenary::alarm catenary::alarm_store catenary::mqtt Threads::Threads
  PRIVATE catenary_warnings)
