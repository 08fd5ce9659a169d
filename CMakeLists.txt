cmake_minimum_required(VERSION 3.25)
project(catenaryd VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Condition monitoring of multi-rope friction hoist catenaries")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(CATENARY_WERROR "Treat warnings as errors" OFF)
# For a build on the machine that runs it (tools/setup turns it on): the model's 8x8 blocks
# use AVX2/FMA where the CPU has them. Off for binaries meant for other machines.
option(CATENARY_NATIVE "Optimise for this machine's CPU (-march=native)" OFF)
if(CATENARY_NATIVE)
  # ISO C++ mode turns floating-point contraction off; allow the fused multiply-adds. GCC 12
  # warns falsely inside its own AVX-512 headers (_mm256_undefined_pd "may be used
  # uninitialized"), so that warning is off for native builds.
  add_compile_options(-march=native -ffp-contract=fast)
endif()
# The libFuzzer targets of tests/fuzz (tools/fuzz builds them in build-fuzz): clang++ only;
# every target is instrumented for coverage and checked by ASan and UBSan, a UBSan finding
# aborts (so that libFuzzer stops on it). Their corpus replays are built in every build.
option(CATENARY_FUZZ "Build the libFuzzer targets (needs clang++, e.g. clang++-14)" OFF)
if(CATENARY_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CATENARY_FUZZ needs clang++ (-DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
option(CATENARY_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(CATENARY_BUILD_BENCHMARKS "Build the Google Benchmarks" ${PROJECT_IS_TOP_LEVEL})

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(CatenaryVersion)
# Where the example configuration goes (absolute for the package, tools/package).
set(CATENARY_CONFIG_INSTALL_DIR "${CMAKE_INSTALL_SYSCONFDIR}/catenaryd" CACHE STRING
    "Where `cmake --install` puts the example configuration (relative: under the install prefix; the package: /etc/catenaryd)")
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
# The wire format's fast JSON path (payloads, recorded-log lines); libsimdjson-dev.
find_package(simdjson 3 REQUIRED CONFIG)
find_package(CLI11 REQUIRED)
find_package(fmt 9 REQUIRED)
find_package(Boost REQUIRED COMPONENTS iostreams)

# Warnings for the project's own targets only (dependencies come in as SYSTEM).
add_library(catenary_warnings INTERFACE)
target_compile_options(catenary_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Wunused
  -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2
  $<$<AND:$<BOOL:${CATENARY_NATIVE}>,$<CXX_COMPILER_ID:GNU>>:-Wno-maybe-uninitialized>
  $<$<BOOL:${CATENARY_WERROR}>:-Werror>)
# GCC 12 with -march=native on a CPU with AVX-512 reports false "(may be) used
# uninitialized" and "array subscript ... outside array bounds" inside its own intrinsics
# headers (avx512fintrin.h, e.g. _mm512_undefined_pd; GCC PR 105593) wherever Eigen's
# kernels are inlined into our code: about 500 lines of a native build that a newcomer reads
# as breakage. These two warnings are off in native GCC 12 builds; the portable builds
# (tools/package, tools/sanitize: no -march=native) keep them, so the project's own code is
# still checked for them.
if(CATENARY_NATIVE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(catenary_warnings INTERFACE -Wno-uninitialized -Wno-array-bounds)
endif()

# A unity build of the product (src/, tools/): each target's .cc files compiled in batches of
# 8, so that the heavy headers (Eigen, nlohmann-json, CLI11, spdlog, cpp-httplib) are parsed
# and their templates instantiated once per batch, not once per file: about 40 % less
# compiler time. The tests stay one file per unit (tests/CMakeLists.txt): their files
# share names in anonymous namespaces, and a test file is what one edits and rebuilds most.
option(CATENARY_UNITY_BUILD "Compile the product's .cc files in batches (CMAKE_UNITY_BUILD)" ON)
if(CATENARY_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
endif()

add_subdirectory(src)
add_subdirectory(tools)

if(CATENARY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The example configuration: config/ as it is (catenaryd.json, aux.json, hoists/, scenarios/),
# so that the relative hoist_file paths resolve where it is installed.
install(DIRECTORY config/ DESTINATION ${CATENARY_CONFIG_INSTALL_DIR} FILES_MATCHING PATTERN "*.json")

# Manual pages (docs/man/*.md, with go-md2man), the documentation, and the Debian package.
include(CatenaryPackage)
