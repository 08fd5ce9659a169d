# Manual pages, documentation and the Debian package (docs/packaging.md).
#
# - Manual pages: docs/man/<tool>.<section>.md, Markdown a person reads as it is, turned into
#   roff by go-md2man at build time (cmake/manpage.cmake adds the title line: name, section,
#   version, date) and compressed with gzip -9n. Built when go-md2man is found
#   (CATENARY_MANPAGES), always for the package.
# - Documentation: README.md and docs/*.md into share/doc/catenaryd.
# - CATENARY_PACKAGE=ON (tools/package): CPack's DEB generator over these install rules, with
#   the copyright file, the changelog, the conffiles and the maintainer scripts of
#   packaging/deb/, dependencies from dpkg-shlibdeps and stripped binaries.

option(CATENARY_PACKAGE "Configure the Debian package (tools/package): cpack -G DEB" OFF)

find_program(CATENARY_GO_MD2MAN go-md2man)
find_program(CATENARY_GZIP gzip)
set(_manpages_default OFF)
if(CATENARY_GO_MD2MAN AND CATENARY_GZIP)
  set(_manpages_default ON)
endif()
option(CATENARY_MANPAGES "Build and install the manual pages (needs go-md2man)" ${_manpages_default})
if(CATENARY_PACKAGE AND NOT CATENARY_MANPAGES)
  message(FATAL_ERROR "CATENARY_PACKAGE needs the manual pages: install go-md2man (tools/setup does)")
endif()

# name  section  manual title
set(_catenary_manpages
  "catenaryd|8|System Manager's Manual"
  "catenary-sim|1|User Commands"
  "catenary-synth|1|User Commands"
  "catenary-replay|1|User Commands"
  "catenary-record|1|User Commands"
  "catenary-watch|1|User Commands"
  "catenary-report|1|User Commands"
  "catenary-web|8|System Manager's Manual")

if(CATENARY_MANPAGES)
  if(NOT CATENARY_GO_MD2MAN OR NOT CATENARY_GZIP)
    message(FATAL_ERROR "CATENARY_MANPAGES needs go-md2man and gzip (tools/setup installs them)")
  endif()
  set(_outputs)
  foreach(entry IN LISTS _catenary_manpages)
    string(REPLACE "|" ";" entry "${entry}")
    list(GET entry 0 name)
    list(GET entry 1 section)
    list(GET entry 2 manual)
    set(src ${PROJECT_SOURCE_DIR}/docs/man/${name}.${section}.md)
    set(out ${PROJECT_BINARY_DIR}/man/${name}.${section}.gz)
    add_custom_command(OUTPUT ${out}
      COMMAND ${CMAKE_COMMAND} -DIN=${src} -DOUT=${out} -DNAME=${name} -DSECTION=${section}
              "-DMANUAL=${manual}" "-DVERSION=${CATENARY_VERSION}" "-DDATE=${CATENARY_VERSION_MONTH}"
              -DGO_MD2MAN=${CATENARY_GO_MD2MAN} -DGZIP=${CATENARY_GZIP}
              -P ${PROJECT_SOURCE_DIR}/cmake/manpage.cmake
      DEPENDS ${src} ${PROJECT_SOURCE_DIR}/cmake/manpage.cmake
      COMMENT "Manual page ${name}(${section})" VERBATIM)
    list(APPEND _outputs ${out})
    install(FILES ${out} DESTINATION ${CMAKE_INSTALL_MANDIR}/man${section})
  endforeach()
  add_custom_target(catenary_manpages ALL DEPENDS ${_outputs})
endif()

file(GLOB _catenary_docs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${_catenary_docs} DESTINATION ${CMAKE_INSTALL_DOCDIR})

if(NOT CATENARY_PACKAGE)
  return()
endif()

# The package installs under /usr with its configuration in /etc/catenaryd and the units where
# Debian 12's systemd and debhelper put them.
if(NOT CMAKE_INSTALL_PREFIX STREQUAL "/usr" OR NOT CATENARY_CONFIG_INSTALL_DIR STREQUAL "/etc/catenaryd")
  message(FATAL_ERROR "CATENARY_PACKAGE needs -DCMAKE_INSTALL_PREFIX=/usr "
                      "-DCATENARY_CONFIG_INSTALL_DIR=/etc/catenaryd (tools/package sets them)")
endif()
set(_pkg ${PROJECT_SOURCE_DIR}/packaging/deb)
set(_gen ${PROJECT_BINARY_DIR}/packaging)
set(CATENARY_PACKAGE_MAINTAINER "catenaryd maintainers <catenaryd@lists.invalid>" CACHE STRING
    "The package's Maintainer field and its changelog's signature")

# The copyright file (Debian's machine-readable format), as it is.
install(FILES ${_pkg}/copyright DESTINATION ${CMAKE_INSTALL_DOCDIR})

# The changelog: an entry for this build's version (the git description), then the
# hand-written entries of packaging/deb/changelog; gzip -9n (no name or time in the header).
file(READ ${_pkg}/changelog _history)
if(CATENARY_DEBIAN_VERSION STREQUAL PROJECT_VERSION AND _history MATCHES "^catenaryd \\(${PROJECT_VERSION}\\)")
  set(_changelog "${_history}")  # a release: its own entry is on top already
else()
  string(CONCAT _changelog "catenaryd (${CATENARY_DEBIAN_VERSION}) unstable; urgency=medium\n\n"
                "  * Built from git ${CATENARY_VERSION}.\n\n"
                " -- ${CATENARY_PACKAGE_MAINTAINER}  ${CATENARY_VERSION_DATE_RFC2822}\n\n${_history}")
endif()
file(WRITE ${_gen}/changelog "${_changelog}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_pkg}/changelog)
add_custom_command(OUTPUT ${_gen}/changelog.gz
  COMMAND ${CATENARY_GZIP} -9nkf ${_gen}/changelog
  DEPENDS ${_gen}/changelog COMMENT "Debian changelog" VERBATIM)
add_custom_target(catenary_changelog ALL DEPENDS ${_gen}/changelog.gz)
install(FILES ${_gen}/changelog.gz DESTINATION ${CMAKE_INSTALL_DOCDIR})

# Every file under /etc/catenaryd is a conffile: dpkg keeps a changed one on upgrade and asks.
file(GLOB_RECURSE _config_files CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/config
     ${PROJECT_SOURCE_DIR}/config/*.json)
list(SORT _config_files)
set(_conffiles "")
foreach(f IN LISTS _config_files)
  string(APPEND _conffiles "${CATENARY_CONFIG_INSTALL_DIR}/${f}\n")
endforeach()
file(WRITE ${_gen}/conffiles "${_conffiles}")

# The maintainer scripts: copied so that CPack takes them from the build tree with 0755.
foreach(script postinst prerm postrm)
  configure_file(${_pkg}/${script} ${_gen}/${script} COPYONLY)
endforeach()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME catenaryd)
set(CPACK_PACKAGE_VERSION ${CATENARY_DEBIAN_VERSION})
set(CPACK_PACKAGE_CONTACT "${CATENARY_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "condition monitoring of multi-rope friction hoist catenaries")
# The long description: CPack indents it and marks the empty line (deb-control(5)).
set(CPACK_PACKAGE_DESCRIPTION
"catenaryd watches the catenaries of a multi-rope friction hoist, the
free rope spans between the drum and the head sheaves. It subscribes over
MQTT to the groove deflection, equilibrator pressure and winder speed
streams, estimates the excitation harmonics, the rope tensions and their
imbalance and each catenary's natural frequencies, runs a Galerkin and
Newmark model of the catenaries in the background, and publishes
ISA-18.2 alarms for SCADA before adjacent ropes can collide.

The package holds the daemon with its systemd units (catenaryd.service,
and catenaryd@.service for further hoists on the same machine), the
example configuration in /etc/catenaryd, the engineer's web page
catenary-web (catenary-web.service), and the tools catenary-sim,
catenary-synth, catenary-replay, catenary-record, catenary-watch and
catenary-report.")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# catenary-sim draws its plots with gnuplot, catenary-web's page its charts with Debian's
# Chart.js (served from /usr/share/javascript/chart.js); a broker and its clients are usually
# elsewhere.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "gnuplot-nox | gnuplot, libjs-chart.js")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "mosquitto, mosquitto-clients")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${_gen}/conffiles ${_gen}/postinst ${_gen}/prerm ${_gen}/postrm)
# Control files 0644, maintainer scripts 0755, whatever the umask (Debian policy 10.9).
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
set(CPACK_DEBIAN_COMPRESSION_TYPE xz)
# Stripped as dh_strip does: symbols, and the .comment and .note sections
# (packaging/deb/strip; lintian's binary-has-unneeded-section).
set(CPACK_STRIP_FILES TRUE)
set(CPACK_INSTALL_DEFAULT_DIRECTORY_PERMISSIONS
    OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
set(CPACK_PACKAGE_DIRECTORY ${PROJECT_BINARY_DIR}/package)
set(CPACK_THREADS 0)
include(CPack)
