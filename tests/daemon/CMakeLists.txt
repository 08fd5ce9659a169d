# catenaryd end to end: the built binary as a child process against a real mosquitto.
if(NOT TARGET catenary_test_broker)
  add_subdirectory(../support ${CMAKE_BINARY_DIR}/tests/support)
endif()

catenary_test(daemon_tests
  SOURCES daemon_test.cc
  LIBS catenary::mqtt catenary_test_broker nlohmann_json::nlohmann_json)
target_compile_definitions(daemon_tests PRIVATE CATENARYD_BINARY="$<TARGET_FILE:catenaryd>")
add_dependencies(daemon_tests catenaryd)

# The unit's exposure score (systemd-analyze security, x10 scale): 2.0 or better.
add_test(NAME daemon_unit_security
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_unit_security.sh
                 ${PROJECT_BINARY_DIR}/systemd/catenaryd.service)
set_tests_properties(daemon_unit_security PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)

# `cmake --install` puts the binary, the unit and the example configuration in place.
add_test(NAME daemon_install
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install-check
                 -DUNIT_DIR=${CATENARY_SYSTEMD_UNIT_DIR}
                 -DSYSCONF_DIR=${CMAKE_INSTALL_SYSCONFDIR} -DBIN_DIR=${CMAKE_INSTALL_BINDIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_check.cmake)
set_tests_properties(daemon_install PROPERTIES TIMEOUT 120)
