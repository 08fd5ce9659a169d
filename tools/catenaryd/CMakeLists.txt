# catenaryd: the daemon (docs/daemon.md), its systemd unit and example configuration.
add_executable(catenaryd main.cc)
target_link_libraries(catenaryd PRIVATE catenary::daemon catenary::service CLI11::CLI11 catenary_warnings)
target_compile_definitions(catenaryd PRIVATE CATENARY_VERSION="${PROJECT_VERSION}")
install(TARGETS catenaryd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The systemd unit: configured into the build directory, installed to the unit directory.
set(CATENARY_SYSTEMD_UNIT_DIR "lib/systemd/system" CACHE STRING
    "Where `cmake --install` puts catenaryd.service (relative: under the install prefix)")
configure_file(${PROJECT_SOURCE_DIR}/systemd/catenaryd.service.in
               ${PROJECT_BINARY_DIR}/systemd/catenaryd.service @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/systemd/catenaryd.service DESTINATION ${CATENARY_SYSTEMD_UNIT_DIR})
