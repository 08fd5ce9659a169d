# Included by ctest after the file gtest_discover_tests() generates: the drift tests need the
# scenario's log and replay (history_drift_log), and they write the history the browser test
# reads (history_drift_db).
if(history_drift_tests_TESTS)
  set_tests_properties(${history_drift_tests_TESTS} PROPERTIES
    FIXTURES_REQUIRED history_drift_log FIXTURES_SETUP history_drift_db)
endif()
# The daemon's history test feeds the same log through a broker.
if(history_daemon_tests_TESTS)
  set_tests_properties(${history_daemon_tests_TESTS} PROPERTIES FIXTURES_REQUIRED history_drift_log)
endif()
