# Synthesis of recorded logs from the model (docs/scenarios.md): the generator core (pure:
# scenario in, messages out) and the scenario file reader (the JSON adapter).
add_library(catenary_synth
  generator.cc
  scenario_reader.cc)
add_library(catenary::synth ALIAS catenary_synth)
target_include_directories(catenary_synth PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(catenary_synth
  PUBLIC catenary::model catenary::config catenary::ingest catenary::wire
  PRIVATE fmt::fmt catenary_warnings)
target_compile_features(catenary_synth PUBLIC cxx_std_20)
