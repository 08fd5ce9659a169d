# catenary-report: the trip history as one self-contained HTML file (docs/history.md).
add_executable(catenary-report main.cc)
target_link_libraries(catenary-report PRIVATE catenary::history CLI11::CLI11 catenary_warnings)
install(TARGETS catenary-report RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
