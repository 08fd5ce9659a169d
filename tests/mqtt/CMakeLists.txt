# tests/CMakeLists.txt does not know tests/support: every area that needs it adds it once.
if(NOT TARGET catenary_test_broker)
  add_subdirectory(../support ${CMAKE_BINARY_DIR}/tests/support)
endif()

catenary_test(mqtt_tests
  SOURCES
    options_test.cc
    connection_test.cc
    progress_test.cc
    resolver_test.cc
    topic_test.cc
    broker_fixture_test.cc
    client_test.cc
    fault_test.cc
    tls_test.cc
    hardening_test.cc
  LIBS catenary::mqtt catenary_test_broker)
# The adapter's internal rooms (src/mqtt/connection.h, ...) are tested alone too.
target_include_directories(mqtt_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/mqtt)
