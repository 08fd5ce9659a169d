# The synthesis library (generator, scenario reader, payload encoder) and catenary-synth end
# to end (the test spawns the built tool).
catenary_test(synth_tests
  SOURCES
    payload_encoder_test.cc
    scenario_reader_test.cc
    generator_test.cc
    synth_tool_test.cc
  LIBS catenary::synth catenary::wire)
target_compile_definitions(synth_tests PRIVATE CATENARY_SYNTH_PATH="$<TARGET_FILE:catenary-synth>")
add_dependencies(synth_tests catenary-synth)
