# The MQTT adapter: libmosquitto behind catenary::mqtt::MqttClient (docs/mqtt.md).
pkg_check_modules(MOSQ REQUIRED IMPORTED_TARGET libmosquitto)
find_package(spdlog REQUIRED)

add_library(catenary_mqtt
  backoff.cc
  callbacks.cc
  client.cc
  connection.cc
  error_text.cc
  handle_setup.cc
  library.cc
  network_thread.cc
  options.cc
  password_file.cc
  progress.cc
  rate_limited_log.cc
  resolver.cc
  socket_state.cc
  topic.cc)
add_library(catenary::mqtt ALIAS catenary_mqtt)
target_include_directories(catenary_mqtt PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_mqtt
  PUBLIC spdlog::spdlog Threads::Threads
  PRIVATE PkgConfig::MOSQ catenary_warnings)
target_compile_features(catenary_mqtt PUBLIC cxx_std_20)
