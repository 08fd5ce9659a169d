# catenaryd: the daemon (docs/daemon.md), its systemd unit and example configuration.
add_executable(catenaryd main.cc)
# --version: CATENARY_VERSION, the git description (cmake/CatenaryVersion.cmake).
target_link_libraries(catenaryd PRIVATE catenary::daemon catenary::service catenary_version CLI11::CLI11
                      catenary_warnings)
install(TARGETS catenaryd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The systemd units: configured into the build directory, installed to the unit directory.
# Both get the same hardening, systemd/hardening.conf (its "##" lines are its own comments).
set(CATENARY_SYSTEMD_UNIT_DIR "lib/systemd/system" CACHE STRING
    "Where `cmake --install` puts catenaryd.service and catenaryd@.service (relative: under the install prefix)")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/systemd/hardening.conf)
# Read as text, not as a list of lines: a list would break a line at each ';'.
file(READ ${PROJECT_SOURCE_DIR}/systemd/hardening.conf _hardening)
string(REGEX REPLACE "(^|\n)##[^\n]*" "" CATENARY_UNIT_HARDENING "${_hardening}")
string(STRIP "${CATENARY_UNIT_HARDENING}" CATENARY_UNIT_HARDENING)
string(APPEND CATENARY_UNIT_HARDENING "\n")
foreach(unit catenaryd.service catenaryd@.service)
  configure_file(${PROJECT_SOURCE_DIR}/systemd/${unit}.in ${PROJECT_BINARY_DIR}/systemd/${unit} @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/systemd/${unit} DESTINATION ${CATENARY_SYSTEMD_UNIT_DIR})
endforeach()

# --check-config's comparison with the other configurations beside the file (shared client
# id, topic prefix or state directory): a library of its own, so that its test links it.
add_library(catenaryd_shared_identity STATIC shared_identity.cc)
target_include_directories(catenaryd_shared_identity PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(catenaryd_shared_identity PUBLIC catenary::config PRIVATE catenary_warnings)
target_link_libraries(catenaryd PRIVATE catenaryd_shared_identity)
