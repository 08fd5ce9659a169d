# The version every binary prints (`--version`) and the Debian package carries, fixed at
# configure time (re-run cmake, as tools/package does, for a new commit to show):
#
#   CATENARY_VERSION         the git description without its leading "v":
#                            `git describe --tags --dirty --always`, e.g. 0.2.0-14-g85631e3-dirty.
#                            With no tag in the history git gives only the commit (85631e3): then
#                            <project version>-<commits>-g<commit>[-dirty], as if the project
#                            version had been tagged at the first commit. Outside git (a
#                            source tarball): PROJECT_VERSION.
#   CATENARY_DEBIAN_VERSION  the same as a Debian version that sorts the way the history goes
#                            (deb-version(7)): 0.2.0 for a tag, 0.2.0+14.g85631e3 after it,
#                            +dirty appended for a build of an uncommitted tree.
set(CATENARY_VERSION "${PROJECT_VERSION}")
set(CATENARY_DEBIAN_VERSION "${PROJECT_VERSION}")
set(CATENARY_GIT_DESCRIPTION "")

find_package(Git QUIET)
if(GIT_FOUND AND EXISTS "${PROJECT_SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" describe --tags --dirty --always
                  WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
                  OUTPUT_VARIABLE CATENARY_GIT_DESCRIPTION OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE _catenary_rc ERROR_QUIET)
  if(NOT _catenary_rc EQUAL 0)
    set(CATENARY_GIT_DESCRIPTION "")
  endif()
endif()

# A bare abbreviated commit (git describe --always with no tag reachable) first: it may start
# with a digit, as a tag does; tags are vX.Y.Z (or X.Y.Z) and have a dot.
if(CATENARY_GIT_DESCRIPTION MATCHES "^([0-9a-f]+)(-dirty)?$" AND NOT CATENARY_GIT_DESCRIPTION MATCHES "^v?[0-9]+\\.")
  # No tag reachable: the commit only. Count the commits so that versions still increase.
  string(REGEX MATCH "^([0-9a-f]+)(-dirty)?$" _m "${CATENARY_GIT_DESCRIPTION}")
  set(_commit "${CMAKE_MATCH_1}")
  set(_dirty "${CMAKE_MATCH_2}")
  execute_process(COMMAND "${GIT_EXECUTABLE}" rev-list --count HEAD
                  WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
                  OUTPUT_VARIABLE _count OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT _count MATCHES "^[0-9]+$")
    set(_count 0)
  endif()
  set(CATENARY_VERSION "${PROJECT_VERSION}-${_count}-g${_commit}${_dirty}")
  set(CATENARY_DEBIAN_VERSION "${PROJECT_VERSION}+${_count}.g${_commit}")
  if(_dirty)
    string(APPEND CATENARY_DEBIAN_VERSION "+dirty")
  endif()
elseif(CATENARY_GIT_DESCRIPTION MATCHES "^v?([0-9][0-9A-Za-z.~+]*)(-([0-9]+)-g([0-9a-f]+))?(-dirty)?$")
  # From a tag: v0.2.0, v0.2.0-14-g85631e3, v0.2.0-dirty, ...
  set(_tag "${CMAKE_MATCH_1}")
  set(_count "${CMAKE_MATCH_3}")
  set(_commit "${CMAKE_MATCH_4}")
  set(_dirty "${CMAKE_MATCH_5}")
  string(REGEX REPLACE "^v" "" CATENARY_VERSION "${CATENARY_GIT_DESCRIPTION}")
  set(CATENARY_DEBIAN_VERSION "${_tag}")
  if(_count)
    string(APPEND CATENARY_DEBIAN_VERSION "+${_count}.g${_commit}")
  endif()
  if(_dirty)
    string(APPEND CATENARY_DEBIAN_VERSION "+dirty")
  endif()
elseif(CATENARY_GIT_DESCRIPTION)
  message(WARNING "git describe gave \"${CATENARY_GIT_DESCRIPTION}\", which is not a version: "
                  "using the project version ${PROJECT_VERSION}")
endif()
# The date of the version (the commit's, so that a rebuild gives the same package; the
# configure time outside git or when SOURCE_DATE_EPOCH says so): man pages and the changelog.
set(CATENARY_VERSION_DATE_RFC2822 "")
if(CATENARY_GIT_DESCRIPTION AND NOT DEFINED ENV{SOURCE_DATE_EPOCH})
  execute_process(COMMAND "${GIT_EXECUTABLE}" log -1 --format=%ct
                  WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
                  OUTPUT_VARIABLE _epoch OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(_epoch MATCHES "^[0-9]+$")
    set(ENV{SOURCE_DATE_EPOCH} "${_epoch}")
    set(_set_epoch TRUE)
  endif()
endif()
# string(TIMESTAMP) uses SOURCE_DATE_EPOCH when it is set.
string(TIMESTAMP CATENARY_VERSION_DATE_RFC2822 "%a, %d %b %Y %H:%M:%S +0000" UTC)
string(TIMESTAMP CATENARY_VERSION_MONTH "%B %Y" UTC)
if(_set_epoch)
  unset(ENV{SOURCE_DATE_EPOCH})
endif()

message(STATUS "catenaryd version ${CATENARY_VERSION} (Debian ${CATENARY_DEBIAN_VERSION})")

# Every tool's --version: CATENARY_VERSION as a compile definition (only the mains use it, so
# a new version recompiles only them).
add_library(catenary_version INTERFACE)
target_compile_definitions(catenary_version INTERFACE CATENARY_VERSION="${CATENARY_VERSION}")
