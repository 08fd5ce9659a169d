# catenary-record: docs/log-tools.md.
add_executable(catenary-record main.cc)
target_link_libraries(catenary-record PRIVATE catenary_version
  catenary_tools_common catenary::wire catenary::mqtt CLI11::CLI11 catenary_warnings)
install(TARGETS catenary-record RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
