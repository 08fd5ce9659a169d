# Included by ctest after the file gtest_discover_tests() generates (TEST_INCLUDE_FILES), which
# lists the discovered tests in e2e_tests_TESTS: they never run at the same time as each other
# (each keeps a broker, catenaryd, a replay and a recorder busy, then two direct replays),
# whatever -j says; another test may still run beside one of them.
if(e2e_tests_TESTS)
  set_tests_properties(${e2e_tests_TESTS} PROPERTIES RESOURCE_LOCK catenary_e2e)
endif()
