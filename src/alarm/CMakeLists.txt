# The alarm core: ISA-18.2 states, rules, transitions. Pure logic: no I/O, no clock.
add_library(catenary_alarm
  alarm_engine.cc
  alarm_id.cc
  alarm_rule.cc
  time_shift.cc
  names.cc)
add_library(catenary::alarm ALIAS catenary_alarm)
target_include_directories(catenary_alarm PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_alarm PRIVATE fmt::fmt catenary_warnings)
target_compile_features(catenary_alarm PUBLIC cxx_std_20)

# The alarm adapter: the state file and its JSON, the outbox on disk. It must not decide an
# alarm (the engine's) or publish one (the daemon's).
add_library(catenary_alarm_store
  state_file_json.cc
  durable_file.cc
  installation.cc
  outbox.cc
  state_store.cc)
add_library(catenary::alarm_store ALIAS catenary_alarm_store)
target_include_directories(catenary_alarm_store PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_alarm_store
  PUBLIC catenary::alarm catenary::json nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt Boost::boost catenary_warnings)
