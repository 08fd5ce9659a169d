# Faults and security: catenaryd and the synth as child processes against a real mosquitto on
# loopback (broker outages, freezes, kills, TLS, passwords, ACLs, bad input), and the bad-file
# corpus under tests/data/bad_*. The whole area runs in about two minutes.
if(NOT TARGET catenary_test_broker)
  add_subdirectory(../support ${CMAKE_BINARY_DIR}/tests/support)
endif()
if(NOT TARGET PkgConfig::MOSQ)
  pkg_check_modules(MOSQ REQUIRED IMPORTED_TARGET libmosquitto)
endif()

catenary_test(faults_tests
  SOURCES broker_faults_test.cc security_test.cc bad_files_test.cc
  LIBS catenary_test_broker PkgConfig::MOSQ nlohmann_json::nlohmann_json)
target_include_directories(faults_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(faults_tests PRIVATE
  CATENARYD_BINARY="$<TARGET_FILE:catenaryd>"
  CATENARY_SYNTH_BINARY="$<TARGET_FILE:catenary-synth>")
add_dependencies(faults_tests catenaryd catenary-synth)

# The disk failing under the daemon (full, EIO, fsync), through an LD_PRELOAD library: an
# executable of its own, left out of the sanitizer builds (tools/sanitize), whose runtimes
# define the same libc functions in the program.
catenary_test(storage_faults_tests
  SOURCES storage_faults_test.cc
  LIBS catenary_test_broker catenary::alarm_store PkgConfig::MOSQ nlohmann_json::nlohmann_json)
target_include_directories(storage_faults_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(storage_faults_tests PRIVATE
  CATENARYD_BINARY="$<TARGET_FILE:catenaryd>"
  CATENARY_FAULT_PRELOAD="$<TARGET_FILE:catenary_fault_preload>")
add_dependencies(storage_faults_tests catenaryd catenary_fault_preload)
