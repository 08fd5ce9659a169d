if(NOT TARGET catenary_test_broker)
  add_subdirectory(../support ${CMAKE_BINARY_DIR}/tests/support)
endif()

catenary_test(alarm_tests
  SOURCES
    alarm_engine_test.cc
    time_shift_test.cc
    alarm_id_test.cc
    durable_file_test.cc
    installation_test.cc
    state_file_json_test.cc
    outbox_test.cc
    state_store_test.cc
    transition_reason_test.cc
  LIBS catenary::alarm catenary::alarm_store catenary_test_support fmt::fmt)
# durable_file.h is the store's own header (not public): its tests read it from src/.
target_include_directories(alarm_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/alarm)
