# systemd-analyze verify + security --offline=yes on the shipped units. The units are
# copied with ExecStart pointing at the built binary (verify checks that it exists).
# Usage: cmake -DANALYZE=... -DUNIT_DIR=... -DBIN=... -P systemd_check.cmake
set(tmp "${CMAKE_CURRENT_BINARY_DIR}/systemd_check")
file(REMOVE_RECURSE "${tmp}")
file(MAKE_DIRECTORY "${tmp}")
foreach(u attentiond.service attentiond.socket)
  file(READ "${UNIT_DIR}/${u}" text)
  string(REPLACE "/usr/bin/attentiond" "${BIN}" text "${text}")
  file(WRITE "${tmp}/${u}" "${text}")
endforeach()
execute_process(COMMAND ${ANALYZE} verify ${tmp}/attentiond.service ${tmp}/attentiond.socket
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("verify: rc=${rc}\n${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "systemd-analyze verify failed")
endif()
# Warnings about things outside our units (no PID 1, missing users on a build machine)
# are tolerated; anything naming our units is not.
string(REGEX MATCHALL "attentiond\\.(service|socket):[0-9]+:[^\n]*" problems "${out}${err}")
if(problems)
  message(FATAL_ERROR "systemd-analyze verify complained about our units:\n${problems}")
endif()
execute_process(COMMAND ${ANALYZE} security --offline=yes --threshold=30 ${tmp}/attentiond.service
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("security: rc=${rc}\n${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "systemd-analyze security: exposure above 3.0 (or the check failed)")
endif()
