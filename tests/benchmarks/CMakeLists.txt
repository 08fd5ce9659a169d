# Google Benchmarks: built with the tests, run by hand (see README, "Benchmarks").
find_package(benchmark REQUIRED)
function(catenary_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark catenary_warnings)
endfunction()

catenary_benchmark(bench_model SOURCES bench_model.cc LIBS catenary::model)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_estimators.cc)
  catenary_benchmark(bench_estimators SOURCES bench_estimators.cc LIBS catenary::estimate catenary::ingest)
endif()
# A bundled scenario's log through the whole pipeline (service::replay_log) against decoding it.
catenary_benchmark(bench_replay SOURCES bench_replay.cc LIBS catenary::service catenary::synth nlohmann_json::nlohmann_json)
target_compile_definitions(bench_replay PRIVATE CATENARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
