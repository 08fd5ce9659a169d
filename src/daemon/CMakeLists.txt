# The live service: configuration, state directory, pipeline, MQTT and systemd wired together
# (docs/daemon.md). The only target that links libsystemd. It must not: decide an alarm,
# estimate, or build a topic or payload (the pipeline's and the wire format's); it moves
# messages between them, the outbox and the client, and keeps the process healthy.
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
find_package(spdlog REQUIRED)

# The broker section -> the MQTT client's options (also used by catenary-web).
add_library(catenary_broker_options broker_options.cc)
add_library(catenary::broker_options ALIAS catenary_broker_options)
target_include_directories(catenary_broker_options PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_broker_options PUBLIC catenary::config catenary::mqtt PRIVATE catenary_warnings)
target_compile_definitions(catenary_broker_options PRIVATE CATENARY_VERSION="${CATENARY_VERSION}")

# Service time and the wall clock's steps (service_clock.h): pure, the readings are arguments.
add_library(catenary_service_clock service_clock.cc)
add_library(catenary::service_clock ALIAS catenary_service_clock)
target_include_directories(catenary_service_clock PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_service_clock PRIVATE catenary_warnings)
target_compile_features(catenary_service_clock PUBLIC cxx_std_20)

add_library(catenary_daemon
  daemon.cc
  gateway_feed.cc
  history_options.cc
  journal_log.cc
  reload.cc
  signals.cc
  sparkplug_output.cc
  status.cc
  storage.cc)
add_library(catenary::daemon ALIAS catenary_daemon)
target_include_directories(catenary_daemon PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_daemon
  PUBLIC catenary::service catenary::service_clock catenary::config catenary::history catenary::broker_options catenary::mqtt catenary::alarm_store
         catenary::sparkplug
         spdlog::spdlog Threads::Threads
  PRIVATE PkgConfig::SYSTEMD catenary_warnings)
target_compile_definitions(catenary_daemon PRIVATE CATENARY_VERSION="${CATENARY_VERSION}")
target_compile_features(catenary_daemon PUBLIC cxx_std_20)
