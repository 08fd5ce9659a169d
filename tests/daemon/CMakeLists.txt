# catenaryd end to end: the built binary as a child process against a real mosquitto.
if(NOT TARGET catenary_test_broker)
  add_subdirectory(../support ${CMAKE_BINARY_DIR}/tests/support)
endif()

catenary_test(daemon_tests
  SOURCES daemon_test.cc
  LIBS catenary::mqtt catenary_test_broker nlohmann_json::nlohmann_json)
target_compile_definitions(daemon_tests PRIVATE CATENARYD_BINARY="$<TARGET_FILE:catenaryd>")
add_dependencies(daemon_tests catenaryd)

# Each unit's exposure score (systemd-analyze security, x10 scale): 2.0 or better. The
# template is scored as an instance (catenaryd@north.service).
add_test(NAME daemon_unit_security
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_unit_security.sh
                 ${PROJECT_BINARY_DIR}/systemd/catenaryd.service)
add_test(NAME daemon_template_unit_security
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_unit_security.sh
                 ${PROJECT_BINARY_DIR}/systemd/catenaryd@.service north)
set_tests_properties(daemon_unit_security daemon_template_unit_security PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60)

# `cmake --install` puts the binaries, the units, the example configuration, the manual
# pages and the documentation in place.
add_test(NAME daemon_install
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install-check
                 -DUNIT_DIR=${CATENARY_SYSTEMD_UNIT_DIR}
                 -DCONFIG_DIR=${CATENARY_CONFIG_INSTALL_DIR} -DBIN_DIR=${CMAKE_INSTALL_BINDIR}
                 -DMAN_DIR=${CMAKE_INSTALL_MANDIR} -DDOC_DIR=${CMAKE_INSTALL_DOCDIR}
                 -DMANPAGES=${CATENARY_MANPAGES}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_check.cmake)
set_tests_properties(daemon_install PROPERTIES TIMEOUT 120)

# --check-config's comparison with the configurations beside the file.
catenary_test(shared_identity_tests
  SOURCES shared_identity_test.cc
  LIBS catenaryd_shared_identity catenary_test_broker nlohmann_json::nlohmann_json)

# Secret files (mode checks, systemd credentials) and --check-config's TLS warning.
catenary_test(secrets_tests
  SOURCES secrets_test.cc
  LIBS catenary::broker_options catenary_test_broker nlohmann_json::nlohmann_json)
target_compile_definitions(secrets_tests PRIVATE CATENARYD_BINARY="$<TARGET_FILE:catenaryd>")
add_dependencies(secrets_tests catenaryd)

# Service time and the wall clock's steps: the service clock alone, and the monitor run on it
# as the daemon runs it, across steps of +-1 h of an injected clock.
catenary_test(service_clock_tests
  SOURCES service_clock_test.cc clock_step_test.cc
  LIBS catenary::service_clock catenary::service catenary::config nlohmann_json::nlohmann_json)

# The daemon in the test's process with an injected clock (no broker needed).
catenary_test(daemon_clock_tests
  SOURCES daemon_clock_test.cc
  LIBS catenary::daemon catenary_test_broker nlohmann_json::nlohmann_json)
