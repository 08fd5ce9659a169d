# The trip history (docs/history.md). The forecast, the recorder and the baseline
# fingerprint are pure (no I/O, no clock); the store is the SQLite adapter (Debian's
# libsqlite3-dev, its C API); History wires them as one consumer of the pipeline's messages.
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET GLOBAL sqlite3)

add_library(catenary_history
  alarm_statistics.cc
  baseline.cc
  forecast.cc
  forecast_json.cc
  history.cc
  history_output.cc
  report.cc
  schema.cc
  sqlite.cc
  store.cc
  svg_plot.cc
  trip_recorder.cc
  trips_document.cc)
add_library(catenary::history ALIAS catenary_history)
target_include_directories(catenary_history PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_history
  PUBLIC catenary::alarm catenary::wire nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::SQLITE3 catenary_warnings)
target_compile_features(catenary_history PUBLIC cxx_std_20)
