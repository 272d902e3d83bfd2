# The demo scenario through the daemon's stages in lockstep with the simulator
# (daemon_lockstep_events): deterministic, unlike the real-time demo test, so it checks
# what the demo must show whatever the machine's load: Alice appears and is verified,
# points at the picture and shows the cornflakes, every person is lost at the end, and
# the events are numbered 1, 2, 3, ... Usage:
#   cmake -DBIN=daemon_lockstep_events -DROOT=<source dir> -P lockstep_demo_check.cmake
execute_process(COMMAND ${BIN} --scenario config/scenarios/demo.yaml WORKING_DIRECTORY ${ROOT}
                OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "daemon_lockstep_events failed (${rc}): ${err}")
endif()
string(REPLACE ";" "\\;" out "${out}")
string(REPLACE "\n" ";" lines "${out}")
list(FILTER lines EXCLUDE REGEX "^$")
set(seq 0)
set(appeared 0)
set(verified 0)
set(lost 0)
set(picture 0)
set(cornflakes 0)
foreach(l IN LISTS lines)
  math(EXPR seq "${seq} + 1")
  if(NOT l MATCHES "\"seq\":${seq}[,}]")
    message(FATAL_ERROR "event ${seq} is not numbered ${seq}: ${l}")
  endif()
  if(l MATCHES "\"event\":\"person_appeared\"")
    math(EXPR appeared "${appeared} + 1")
  elseif(l MATCHES "\"event\":\"person_verified\"")
    math(EXPR verified "${verified} + 1")
  elseif(l MATCHES "\"event\":\"person_lost\"")
    math(EXPR lost "${lost} + 1")
  elseif(l MATCHES "\"event\":\"pointing\"" AND l MATCHES "\"target\":\"picture\"")
    math(EXPR picture "${picture} + 1")
  elseif(l MATCHES "\"event\":\"showing\"" AND l MATCHES "\"object\":\"cornflakes\"")
    math(EXPR cornflakes "${cornflakes} + 1")
  endif()
endforeach()
if(appeared LESS 2 OR verified LESS 1 OR picture LESS 1 OR cornflakes LESS 1 OR NOT lost EQUAL appeared)
  message(FATAL_ERROR "demo in lockstep: ${appeared} appeared, ${verified} verified, ${lost} lost, "
                      "${picture} pointing at the picture, ${cornflakes} showing cornflakes:\n${err}\n${out}")
endif()
message(STATUS "demo in lockstep: ${seq} events; ${appeared} persons, ${picture} x picture, ${cornflakes} x cornflakes")
