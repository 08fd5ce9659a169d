# The bundled scenarios end to end through a real broker: catenary-synth makes the log,
# catenary-replay feeds it to mosquitto, catenaryd (a child process, "clock": "event")
# raises the alarms, catenary-record records what was fed, catenaryd --replay replays both
# logs directly; every run must raise the same set, and the set the scenario expects.
# flood_test.cc: the paper's case at x1 under a flood of 100x its message rate and of
# maximum-size payloads for 60 s (about 80 s in all): catenaryd's RSS stays bounded, its
# estimates and alarms keep coming, every drop is counted.
if(NOT TARGET catenary_test_broker)
  add_subdirectory(../support ${CMAKE_BINARY_DIR}/tests/support)
endif()

catenary_test(e2e_tests
  SOURCES e2e_test.cc flood_test.cc
  LIBS catenary::mqtt catenary_test_broker nlohmann_json::nlohmann_json)
target_compile_definitions(e2e_tests PRIVATE
  CATENARYD_BINARY="$<TARGET_FILE:catenaryd>"
  CATENARY_SYNTH_BINARY="$<TARGET_FILE:catenary-synth>"
  CATENARY_REPLAY_BINARY="$<TARGET_FILE:catenary-replay>"
  CATENARY_RECORD_BINARY="$<TARGET_FILE:catenary-record>")
add_dependencies(e2e_tests catenaryd catenary-synth catenary-replay catenary-record)
# After the file gtest_discover_tests() adds, so the tests exist when it runs.
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/serial_tests.cmake)
