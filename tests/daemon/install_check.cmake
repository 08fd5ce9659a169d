# cmake -DBUILD_DIR= -DPREFIX= -DUNIT_DIR= -DSYSCONF_DIR= -DBIN_DIR= -P install_check.cmake
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX}
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install ${BUILD_DIR} --prefix ${PREFIX} failed: ${rc} "
                      "(it needs every installed target built: cmake --build ${BUILD_DIR})")
endif()
foreach(f ${BIN_DIR}/catenaryd ${UNIT_DIR}/catenaryd.service ${SYSCONF_DIR}/catenaryd/catenaryd.json
          ${SYSCONF_DIR}/catenaryd/hoists/yaoqiao.json)
  if(NOT EXISTS ${PREFIX}/${f})
    message(FATAL_ERROR "not installed: ${PREFIX}/${f}")
  endif()
endforeach()
file(READ ${PREFIX}/${UNIT_DIR}/catenaryd.service unit)
if(NOT unit MATCHES "ExecStart=/[^\n]*/catenaryd --config /etc/catenaryd/catenaryd.json")
  message(FATAL_ERROR "the installed unit has no configured ExecStart")
endif()
# The installed example configuration is valid where it lies: its hoist_file resolves.
execute_process(COMMAND ${PREFIX}/${BIN_DIR}/catenaryd --check-config
                        ${PREFIX}/${SYSCONF_DIR}/catenaryd/catenaryd.json
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the installed configuration does not check: ${out}${err}")
endif()
message(STATUS "installed into ${PREFIX}: ${out}")
