# A fleet (docs/fleet.md): two catenaryd on a site mosquitto, bridged to a central mosquitto
# whose link is cut and which is killed for 60 s while alarms are raised; every event arrives
# at a central persistent subscriber exactly once after deduplication, the retained states
# agree. About two minutes (the outage is one of them): label `fleet`, run alone with
# `ctest -L fleet`.
if(NOT TARGET catenary_test_broker)
  add_subdirectory(../support ${CMAKE_BINARY_DIR}/tests/support)
endif()

catenary_test(fleet_tests
  SOURCES fleet_test.cc
  LIBS catenary_test_broker nlohmann_json::nlohmann_json)
target_compile_definitions(fleet_tests PRIVATE
  CATENARYD_BINARY="$<TARGET_FILE:catenaryd>"
  CATENARY_SYNTH_BINARY="$<TARGET_FILE:catenary-synth>"
  CATENARY_REPLAY_BINARY="$<TARGET_FILE:catenary-replay>")
add_dependencies(fleet_tests catenaryd catenary-synth catenary-replay)
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/fleet_labels.cmake)
