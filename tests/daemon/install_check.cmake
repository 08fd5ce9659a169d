# cmake -DBUILD_DIR= -DPREFIX= -DUNIT_DIR= -DCONFIG_DIR= -DBIN_DIR= -DMAN_DIR= -DDOC_DIR=
#       -DMANPAGES= -P install_check.cmake
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX}
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install ${BUILD_DIR} --prefix ${PREFIX} failed: ${rc} "
                      "(it needs every installed target built: cmake --build ${BUILD_DIR})")
endif()
set(expected ${BIN_DIR}/catenaryd ${UNIT_DIR}/catenaryd.service ${UNIT_DIR}/catenaryd@.service
    ${CONFIG_DIR}/catenaryd.json ${CONFIG_DIR}/north.json ${CONFIG_DIR}/hoists/yaoqiao.json
    ${CONFIG_DIR}/hoists/six-rope.json ${DOC_DIR}/README.md ${DOC_DIR}/packaging.md ${DOC_DIR}/fleet.md)
foreach(tool catenary-sim catenary-synth catenary-replay catenary-record catenary-watch catenary-report)
  list(APPEND expected ${BIN_DIR}/${tool})
  if(MANPAGES)
    list(APPEND expected ${MAN_DIR}/man1/${tool}.1.gz)
  endif()
endforeach()
list(APPEND expected ${BIN_DIR}/catenary-web ${UNIT_DIR}/catenary-web.service)
if(MANPAGES)
  list(APPEND expected ${MAN_DIR}/man8/catenaryd.8.gz ${MAN_DIR}/man8/catenary-web.8.gz)
endif()
foreach(f ${expected})
  if(NOT EXISTS ${PREFIX}/${f})
    message(FATAL_ERROR "not installed: ${PREFIX}/${f}")
  endif()
endforeach()
file(READ ${PREFIX}/${UNIT_DIR}/catenaryd.service unit)
if(NOT unit MATCHES "ExecStart=/[^\n]*/catenaryd --config /etc/catenaryd/catenaryd.json")
  message(FATAL_ERROR "the installed unit has no configured ExecStart")
endif()
file(READ ${PREFIX}/${UNIT_DIR}/catenaryd@.service template)
foreach(line "ExecStart=/[^\n]*/catenaryd --config /etc/catenaryd/%i.json" "StateDirectory=catenaryd-%i\n"
             "User=catenaryd-%i\n" "WatchdogSec=30s\n" "SystemCallFilter=@system-service\n")
  if(NOT template MATCHES "${line}")
    message(FATAL_ERROR "the installed template unit has no ${line}")
  endif()
endforeach()
# The same hardening in both: every line of systemd/hardening.conf in each.
file(STRINGS ${CMAKE_CURRENT_LIST_DIR}/../../systemd/hardening.conf hardening REGEX "^[A-Za-z]")
foreach(line ${hardening})
  string(FIND "${unit}" "\n${line}\n" a)
  string(FIND "${template}" "\n${line}\n" b)
  if(a EQUAL -1 OR b EQUAL -1)
    message(FATAL_ERROR "hardening line \"${line}\" missing from a unit")
  endif()
endforeach()
# Every line of both units is a section, a comment, empty or a setting (a line the
# configuration broke in two is none of these: systemd would ignore it).
foreach(text unit template)
  string(REPLACE ";" "\\;" lines "${${text}}")  # a ';' in a comment stays in its line
  string(REPLACE "\n" ";" lines "${lines}")
  foreach(line IN LISTS lines)
    if(NOT line STREQUAL "" AND NOT line MATCHES "^[#;[]" AND NOT line MATCHES "^[A-Za-z][A-Za-z0-9-]*=")
      message(FATAL_ERROR "the installed ${text} has a line that is not a setting: \"${line}\"")
    endif()
  endforeach()
endforeach()
# The installed example configurations are valid where they lie: their hoist_file resolves.
foreach(config catenaryd.json north.json)
  execute_process(COMMAND ${PREFIX}/${BIN_DIR}/catenaryd --check-config ${PREFIX}/${CONFIG_DIR}/${config}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the installed ${config} does not check: ${out}${err}")
  endif()
  message(STATUS "installed into ${PREFIX}: ${out}")
endforeach()
