# catenary-replay: docs/log-tools.md.
if(NOT TARGET PkgConfig::MOSQ)
  pkg_check_modules(MOSQ REQUIRED IMPORTED_TARGET libmosquitto)
endif()
add_executable(catenary-replay main.cc)
target_link_libraries(catenary-replay PRIVATE catenary_version
  catenary_tools_common catenary::ingest_json catenary::mqtt PkgConfig::MOSQ CLI11::CLI11 catenary_warnings)
install(TARGETS catenary-replay RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
