# catenary-web (docs/web.md): its parts (web_unit_tests), the built binary's HTTP security
# against a test broker (web_http_tests), and the page in Debian's headless chromium against
# a live catenaryd fed the paper's fault case (web_browser_tests; node + puppeteer-core from
# tests/web/package.json, installed by tools/setup).
if(NOT TARGET catenary_test_broker)
  add_subdirectory(../support ${CMAKE_BINARY_DIR}/tests/support)
endif()
if(NOT TARGET PkgConfig::HTTPLIB)
  pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
endif()

catenary_test(web_unit_tests
  SOURCES web_unit_test.cc trip_history_test.cc
  LIBS catenary::web catenary::history catenary_test_support nlohmann_json::nlohmann_json)

catenary_test(web_http_tests
  SOURCES web_http_test.cc
  LIBS catenary::web catenary_test_broker PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)
target_compile_definitions(web_http_tests PRIVATE CATENARY_WEB_BINARY="$<TARGET_FILE:catenary-web>")
add_dependencies(web_http_tests catenary-web)

catenary_test(web_browser_tests
  SOURCES web_browser_test.cc
  LIBS catenary::web catenary::mqtt catenary_test_broker nlohmann_json::nlohmann_json)
target_compile_definitions(web_browser_tests PRIVATE
  CATENARY_WEB_BINARY="$<TARGET_FILE:catenary-web>"
  CATENARYD_BINARY="$<TARGET_FILE:catenaryd>"
  CATENARY_SYNTH_BINARY="$<TARGET_FILE:catenary-synth>"
  CATENARY_REPLAY_BINARY="$<TARGET_FILE:catenary-replay>"
  HISTORY_DRIFT_DB="${CMAKE_BINARY_DIR}/tests/history/drift/history.db")
add_dependencies(web_browser_tests catenary-web catenaryd catenary-synth catenary-replay)
# The browser test keeps a broker, catenaryd, a replay, catenary-web and chromium busy: never
# beside the end-to-end tests.
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/serial_tests.cmake)

# The unit's exposure score, as catenaryd's: 2.0 or better.
add_test(NAME web_unit_security
         COMMAND sh ${PROJECT_SOURCE_DIR}/tests/daemon/check_unit_security.sh
                 ${PROJECT_BINARY_DIR}/systemd/catenary-web.service)
set_tests_properties(web_unit_security PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)
