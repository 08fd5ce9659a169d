# Included by ctest after the file gtest_discover_tests() generates: the browser tests share
# the end-to-end tests' lock (each runs a whole hoist through a broker).
if(web_browser_tests_TESTS)
  set_tests_properties(${web_browser_tests_TESTS} PROPERTIES RESOURCE_LOCK catenary_e2e)
endif()
