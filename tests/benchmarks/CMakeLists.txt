# Google Benchmarks: built with the tests, run by hand (see README, "Benchmarks").
find_package(benchmark REQUIRED)
function(catenary_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark catenary_warnings)
endfunction()

catenary_benchmark(bench_model SOURCES bench_model.cc LIBS catenary::model)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_estimators.cc)
  catenary_benchmark(bench_estimators SOURCES bench_estimators.cc LIBS catenary::estimate)
endif()
