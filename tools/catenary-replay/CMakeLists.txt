# catenary-replay: docs/log-tools.md.
add_executable(catenary-replay main.cc)
target_link_libraries(catenary-replay PRIVATE catenary_version
  catenary_tools_common catenary::wire catenary::mqtt CLI11::CLI11 catenary_warnings)
install(TARGETS catenary-replay RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
