# catenary-report: the trip history as one self-contained HTML file (docs/history.md).
add_executable(catenary-report main.cc)
# --version: CATENARY_VERSION, the git description (cmake/CatenaryVersion.cmake).
target_link_libraries(catenary-report PRIVATE catenary_version catenary::history CLI11::CLI11 catenary_warnings)
install(TARGETS catenary-report RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
