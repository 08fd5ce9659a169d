# catenary-web: the engineer's page (docs/web.md) and its systemd unit.
if(NOT TARGET PkgConfig::SYSTEMD)
  pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
endif()
find_package(spdlog REQUIRED)
add_executable(catenary-web main.cc)
target_link_libraries(catenary-web PRIVATE catenary::web PkgConfig::SYSTEMD CLI11::CLI11 spdlog::spdlog
                                           catenary_warnings)
target_compile_definitions(catenary-web PRIVATE CATENARY_VERSION="${CATENARY_VERSION}")
install(TARGETS catenary-web RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

configure_file(${PROJECT_SOURCE_DIR}/systemd/catenary-web.service.in
               ${PROJECT_BINARY_DIR}/systemd/catenary-web.service @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/systemd/catenary-web.service DESTINATION ${CATENARY_SYSTEMD_UNIT_DIR})
