# catenary-sim end to end: the test executable spawns the built tool.
catenary_test(tools_tests
  SOURCES catenary_sim_test.cc
  LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(tools_tests PRIVATE CATENARY_SIM_PATH="$<TARGET_FILE:catenary-sim>")
add_dependencies(tools_tests catenary-sim)
