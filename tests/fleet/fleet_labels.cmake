# Included by ctest after the file gtest_discover_tests() generates (TEST_INCLUDE_FILES): the
# fleet test gets its label, and shares the end-to-end tests' lock (each keeps daemons, a
# replay and brokers busy: two of them at once would starve each other on 2 cores), whatever
# -j says; lighter tests still run beside it.
if(fleet_tests_TESTS)
  set_tests_properties(${fleet_tests_TESTS} PROPERTIES LABELS fleet RESOURCE_LOCK catenary_e2e TIMEOUT 400)
endif()
