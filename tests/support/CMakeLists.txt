# Test support shared by the tests that need a real broker or run the built programs
# (tests/mqtt, tests/daemon, tests/faults, tests/e2e, ...): a mosquitto broker on a loopback
# port, a throw-away PKI, an independent observer, a child process with its output in a log
# file, and whole text files in and out.
if(NOT TARGET PkgConfig::MOSQ)
  pkg_check_modules(MOSQ REQUIRED IMPORTED_TARGET libmosquitto)
endif()
add_library(catenary_test_broker STATIC mosquitto_broker.cc child_process.cc text_file.cc)
target_include_directories(catenary_test_broker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(catenary_test_broker
  PUBLIC Threads::Threads
  PRIVATE PkgConfig::MOSQ catenary_warnings)
target_compile_features(catenary_test_broker PUBLIC cxx_std_20)
