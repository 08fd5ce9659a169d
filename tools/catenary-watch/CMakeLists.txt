# catenary-watch: catenaryd's alarms for a person (docs/log-tools.md).
add_executable(catenary-watch main.cc)
target_link_libraries(catenary-watch PRIVATE catenary_version
  catenary_tools_common catenary::mqtt catenary::wire nlohmann_json::nlohmann_json CLI11::CLI11 catenary_warnings)
install(TARGETS catenary-watch RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
