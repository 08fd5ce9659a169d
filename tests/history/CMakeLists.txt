# The trip history: store, recorder, forecast, baseline (history_tests); the slow-drift
# scenario through the real pipeline (history_drift_tests, after the history_drift_log
# fixture made its log and replay); the report in headless Chromium (tests/browser).
if(NOT TARGET catenary_test_broker)
  add_subdirectory(../support ${CMAKE_BINARY_DIR}/tests/support)
endif()

# A child that writes trips until it is killed (the crash test).
add_executable(history_crash_writer crash_writer.cc)
target_link_libraries(history_crash_writer PRIVATE catenary::history catenary_warnings)

catenary_test(history_tests
  SOURCES store_test.cc recorder_test.cc forecast_test.cc baseline_test.cc history_test.cc alarm_statistics_test.cc
  LIBS catenary::history catenary::model catenary_test_broker PkgConfig::SQLITE3)
target_compile_definitions(history_tests PRIVATE
  HISTORY_CRASH_WRITER="$<TARGET_FILE:history_crash_writer>"
  CATENARY_REPORT_BINARY="$<TARGET_FILE:catenary-report>")
add_dependencies(history_tests history_crash_writer catenary-report)

# The slow-drift scenario: catenary-synth writes its log, catenaryd --replay --history its
# output and its trip history, once.
set(DRIFT_DIR ${CMAKE_CURRENT_BINARY_DIR}/drift)
add_test(NAME history_drift_log
  COMMAND ${CMAKE_COMMAND}
    -DSYNTH=$<TARGET_FILE:catenary-synth> -DCATENARYD=$<TARGET_FILE:catenaryd>
    -DSOURCE=${PROJECT_SOURCE_DIR} -DOUT=${DRIFT_DIR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/make_drift_log.cmake)
set_tests_properties(history_drift_log PROPERTIES FIXTURES_SETUP history_drift_log TIMEOUT 900)

catenary_test(history_drift_tests
  SOURCES drift_scenario_test.cc
  LIBS catenary::history catenary::wire)
target_compile_definitions(history_drift_tests PRIVATE HISTORY_DRIFT_DIR="${DRIFT_DIR}")
add_dependencies(history_drift_tests catenary-synth catenaryd)
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/drift_fixtures.cmake)

# The history as catenaryd writes it: killed mid-write; the baseline command through a broker.
catenary_test(history_daemon_tests
  SOURCES daemon_history_test.cc
  LIBS catenary_test_broker nlohmann_json::nlohmann_json PkgConfig::SQLITE3)
target_compile_definitions(history_daemon_tests PRIVATE
  HISTORY_DRIFT_DIR="${DRIFT_DIR}"
  CATENARYD_BINARY="$<TARGET_FILE:catenaryd>")
add_dependencies(history_daemon_tests catenaryd)
