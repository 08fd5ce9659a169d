# The alarm core: ISA-18.2 states, rules, transitions. Pure logic: no I/O, no clock.
add_library(catenary_alarm
  alarm_engine.cc
  alarm_id.cc
  alarm_rule.cc
  names.cc)
add_library(catenary::alarm ALIAS catenary_alarm)
target_include_directories(catenary_alarm PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_alarm PRIVATE catenary_warnings)
target_compile_features(catenary_alarm PUBLIC cxx_std_20)

# The alarm adapter: payload JSON, the state store and the outbox on disk.
add_library(catenary_alarm_store
  alarm_json.cc
  durable_file.cc
  outbox.cc
  state_store.cc)
add_library(catenary::alarm_store ALIAS catenary_alarm_store)
target_include_directories(catenary_alarm_store PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_alarm_store
  PUBLIC catenary::alarm catenary::json nlohmann_json::nlohmann_json
  PRIVATE catenary_warnings)
