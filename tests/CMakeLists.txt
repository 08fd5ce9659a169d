# One file per unit (see CATENARY_UNITY_BUILD in the top-level CMakeLists.txt).
set(CMAKE_UNITY_BUILD OFF)

find_package(GTest REQUIRED)
include(GoogleTest)

# The test sources' compile time is most of a build: about 12 s per file at -O3, half of it
# parsing GoogleTest, nlohmann-json, Eigen and spdlog again for each file. So the test
# sources are compiled at -O1 (what they run is the product's code, in its libraries at the
# build's own level) and share one precompiled header of those libraries. GCC can use the
# header only where the options it depends on match: every test links catenary_test_pch for
# the same usage requirements and -O1. CMake adds -Winvalid-pch, so with warnings as errors
# a test whose options stop matching fails to build instead of quietly losing the header.
find_package(spdlog REQUIRED)
add_library(catenary_test_pch STATIC test_pch.cc)
target_link_libraries(catenary_test_pch PUBLIC GTest::gtest nlohmann_json::nlohmann_json Eigen3::Eigen spdlog::spdlog
                                        PRIVATE catenary_warnings)
# GCC 12 at -O1 reports false overflows in std::string's operator+ (-Wstringop-overflow).
target_compile_options(catenary_test_pch PUBLIC -O1 $<$<CXX_COMPILER_ID:GNU>:-Wno-stringop-overflow>)
target_precompile_headers(catenary_test_pch PRIVATE
  <gtest/gtest.h> <nlohmann/json.hpp> <Eigen/Dense> <spdlog/spdlog.h>
  <algorithm> <chrono> <cmath> <filesystem> <fstream> <functional> <map> <memory> <optional>
  <set> <sstream> <string> <thread> <vector>)

# One executable per area; each test case is registered with CTest on its own.
function(catenary_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main catenary_test_pch catenary_warnings)
  target_precompile_headers(${name} REUSE_FROM catenary_test_pch)
  target_compile_definitions(${name} PRIVATE
    CATENARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CATENARY_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

catenary_test(model_tests
  SOURCES
    model/cruise_response_test.cc
    model/excitation_test.cc
    model/fast_trip_test.cc
    model/galerkin_test.cc
    model/gyroscopic_modes_test.cc
    model/natural_frequencies_test.cc
    model/newmark_test.cc
    model/paper_test.cc
    model/resonance_curve_test.cc
    model/resonance_test.cc
    model/simulation_test.cc
    model/spectrum_peak_test.cc
    model/speed_envelope_test.cc
    model/speed_profile_test.cc
    model/tension_test.cc
  LIBS catenary::model nlohmann_json::nlohmann_json)

catenary_test(config_tests
  SOURCES config/daemon_config_test.cc config/hoist_file_test.cc config/json_reader_test.cc
  LIBS catenary::config)

add_subdirectory(tools)
foreach(area estimate ingest wire alarm mqtt service synth log_tools daemon fuzz faults e2e fleet web sparkplug history browser)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

if(CATENARY_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
