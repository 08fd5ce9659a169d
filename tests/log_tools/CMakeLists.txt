# catenary-replay and catenary-record end to end against a real mosquitto (tests/support).
if(NOT TARGET catenary_test_broker)
  add_subdirectory(../support ${CMAKE_BINARY_DIR}/tests/support)
endif()

catenary_test(log_tools_tests
  SOURCES replay_record_test.cc
  LIBS catenary::synth catenary::wire catenary_test_broker)
target_compile_definitions(log_tools_tests PRIVATE
  CATENARY_REPLAY_PATH="$<TARGET_FILE:catenary-replay>"
  CATENARY_RECORD_PATH="$<TARGET_FILE:catenary-record>")
add_dependencies(log_tools_tests catenary-replay catenary-record)
