# Included by ctest after the file gtest_discover_tests() generates: the browser tests share
# the end-to-end tests' lock (each runs a whole hoist through a broker).
if(web_browser_tests_TESTS)
  # The History view reads the slow-drift history (tests/history's fixture).
  set_tests_properties(${web_browser_tests_TESTS} PROPERTIES RESOURCE_LOCK catenary_e2e
                       FIXTURES_REQUIRED history_drift_log)
endif()
