# docs/config.md must list every key the fake-hardware config declares, with the same
# type, unit, default, range and description as `attentiond --print-schema` gives (the doc
# is generated; this catches a key added or changed without regenerating it). The robot
# config's real-device keys are not checked: on a machine without CAN or cameras their
# drivers stop the schema walk early, so that part depends on the machine. Usage:
#   cmake -DBIN=attentiond -DDOC=docs/config.md -DFAKE_CONFIG=config/attentiond-fake.yaml -P config_doc_check.cmake
execute_process(COMMAND ${BIN} --print-schema --config ${FAKE_CONFIG}
                OUTPUT_VARIABLE schema ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "attentiond --print-schema failed (${rc}): ${err}")
endif()
file(READ ${DOC} doc)

# the table rows of a Markdown text: lines starting with "| `"
function(table_rows text out)
  string(REPLACE ";" "\\;" text "${text}")
  string(REPLACE "\n" ";" lines "${text}")
  set(rows "")
  foreach(l IN LISTS lines)
    if(l MATCHES "^\\| `")
      list(APPEND rows "${l}")
    endif()
  endforeach()
  set(${out} "${rows}" PARENT_SCOPE)
endfunction()

table_rows("${schema}" want_rows)
table_rows("${doc}" have_rows)
list(LENGTH want_rows n_want)
if(n_want LESS 50)
  message(FATAL_ERROR "--print-schema gave only ${n_want} key rows: is its format still a Markdown table?")
endif()
# Keys outside devices.* must match row for row; a device key's default depends on the
# config (the doc shows the robot's drivers), so for those the key must be there.
set(missing "")
foreach(row IN LISTS want_rows)
  string(REGEX MATCH "^\\| `([^`]*)`" _ "${row}")
  set(key "${CMAKE_MATCH_1}")
  if(key MATCHES "^devices\\.")
    string(FIND "${doc}" "| `${key}` |" at)
    if(at EQUAL -1)
      list(APPEND missing "${row}")
    endif()
  else()
    list(FIND have_rows "${row}" at)
    if(at EQUAL -1)
      list(APPEND missing "${row}")
    endif()
  endif()
endforeach()
if(missing)
  string(REPLACE ";" "\n  " missing_text "${missing}")
  message(FATAL_ERROR "docs/config.md is out of date; regenerate its table with "
                      "`attentiond --print-schema`. Declared so, but not in the doc:\n  ${missing_text}")
endif()
message(STATUS "docs/config.md lists all ${n_want} keys of the fake-hardware config as declared")
