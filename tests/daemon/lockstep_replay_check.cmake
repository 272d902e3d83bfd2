# Record then replay (issue 19): the demo scenario through the daemon's stages in lockstep
# with the simulator, recorded into MCAP by the daemon's own writer (--record), then the
# recording fed to the same stages without the simulator (--replay) must give the same
# events, line for line (persons, verifications, pointing and showing gestures, losses).
# The file is also read back completely. Usage:
#   cmake -DBIN=daemon_lockstep_events -DROOT=<source dir> -DWORK=<dir> -P lockstep_replay_check.cmake
file(MAKE_DIRECTORY ${WORK})
set(rec ${WORK}/demo.mcap)
execute_process(COMMAND ${BIN} --scenario config/scenarios/demo.yaml --record ${rec} WORKING_DIRECTORY ${ROOT}
                OUTPUT_VARIABLE live ERROR_VARIABLE err1 RESULT_VARIABLE rc1)
if(NOT rc1 EQUAL 0)
  message(FATAL_ERROR "recording run failed (${rc1}): ${err1}")
endif()
execute_process(COMMAND ${BIN} --replay ${rec} WORKING_DIRECTORY ${ROOT}
                OUTPUT_VARIABLE replayed ERROR_VARIABLE err2 RESULT_VARIABLE rc2)
file(REMOVE ${rec})
if(NOT rc2 EQUAL 0)
  message(FATAL_ERROR "replay failed (${rc2}): ${err2}")
endif()
if(NOT err2 MATCHES " 0 undecodable" OR err2 MATCHES "cut short")
  message(FATAL_ERROR "the replay did not read the whole recording cleanly: ${err2}")
endif()
string(REGEX MATCHALL "\n" n "${live}")
list(LENGTH n lines)
if(lines LESS 6 OR NOT live MATCHES "\"event\":\"pointing\"" OR NOT live MATCHES "\"event\":\"showing\"")
  message(FATAL_ERROR "the live run gave too few events to compare (${lines}):\n${live}")
endif()
if(NOT live STREQUAL replayed)
  message(FATAL_ERROR "recorded then replayed, the events differ:\n--- live\n${live}--- replayed\n${replayed}\n${err2}")
endif()
string(REGEX MATCH "[0-9.]+x real time" speed "${err2}")
message(STATUS "record -> replay: ${lines} events identical; replay ${speed}")
