# Test support shared by the tests (tests/mqtt, tests/daemon, tests/faults, tests/e2e,
# tests/alarm, ...), each piece once:
#   catenary_test_support: a temporary directory, whole text files in and out, a child process
#     with its output in files, a NOTIFY_SOCKET stand-in, and the skip-or-fail rule for a
#     missing tool (CI=true fails);
#   catenary_test_broker: a mosquitto broker on a loopback port, a throw-away PKI, a TCP
#     forwarder whose link a test can cut (tcp_proxy.h), an independent MQTT observer and a
#     flooding publisher on plain libmosquitto (never the code under test).
# An area adds it with `if(NOT TARGET catenary_test_broker) add_subdirectory(../support ...)`.
if(NOT TARGET PkgConfig::MOSQ)
  pkg_check_modules(MOSQ REQUIRED IMPORTED_TARGET libmosquitto)
endif()
find_package(GTest REQUIRED)

add_library(catenary_test_support STATIC temp_dir.cc text_file.cc child_process.cc eventually.cc require.cc
  notify_socket.cc)
target_include_directories(catenary_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(catenary_test_support PUBLIC Threads::Threads GTest::gtest PRIVATE catenary_warnings)
target_compile_features(catenary_test_support PUBLIC cxx_std_20)

add_library(catenary_test_broker STATIC mosquitto_broker.cc mqtt_observer.cc tcp_proxy.cc mqtt_flooder.cc)
target_link_libraries(catenary_test_broker
  PUBLIC catenary_test_support
  PRIVATE PkgConfig::MOSQ catenary_warnings)
target_compile_features(catenary_test_broker PUBLIC cxx_std_20)

# The storage fault tests' LD_PRELOAD library (fault_preload.cc): file system calls fail on
# chosen paths. A module, never linked into a program; without the project's warnings (it
# defines libc's functions, with their C signatures).
add_library(catenary_fault_preload MODULE fault_preload.cc)
target_link_libraries(catenary_fault_preload PRIVATE ${CMAKE_DL_LIBS})
set_target_properties(catenary_fault_preload PROPERTIES UNITY_BUILD OFF PREFIX "")
