if(NOT TARGET catenary_test_broker)
  add_subdirectory(../support ${CMAKE_BINARY_DIR}/tests/support)
endif()

catenary_test(alarm_tests
  SOURCES
    alarm_engine_test.cc
    alarm_id_test.cc
    alarm_json_test.cc
    outbox_test.cc
    state_store_test.cc
  LIBS catenary::alarm catenary::alarm_store catenary_test_support)
