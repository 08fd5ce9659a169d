# Fuzz targets (libFuzzer's LLVMFuzzerTestOneInput), each with a seed corpus in
# corpus/<target>/. In every build, <target>_replay links the same entry point with a main
# that runs each corpus file once (CTest: fuzz_replay_<target>). With CATENARY_FUZZ (clang
# only, see the top-level CMakeLists.txt and tools/fuzz) the libFuzzer executables
# <target> are added too.
function(catenary_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  add_executable(${name}_replay ${name}.cc replay_main.cc)
  target_link_libraries(${name}_replay PRIVATE ${ARG_LIBS} catenary_warnings)
  target_compile_definitions(${name}_replay PRIVATE CATENARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME fuzz_replay_${name} COMMAND ${name}_replay ${corpus})
  set_tests_properties(fuzz_replay_${name} PROPERTIES TIMEOUT 300)
  if(CATENARY_FUZZ)
    add_executable(${name} ${name}.cc)
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} catenary_warnings)
    target_compile_definitions(${name} PRIVATE CATENARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endif()
endfunction()

catenary_fuzz_target(fuzz_payload_decoder LIBS catenary::wire)
catenary_fuzz_target(fuzz_log_reader LIBS catenary::wire)
catenary_fuzz_target(fuzz_daemon_config LIBS catenary::config)
catenary_fuzz_target(fuzz_scenario_reader LIBS catenary::synth)
catenary_fuzz_target(fuzz_sparkplug LIBS catenary::sparkplug)
