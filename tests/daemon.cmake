# Integration tests of attentiond: the real binary on fake hardware over its socket,
# every shipped config, and the systemd unit checks.
if(TARGET attentiond)
  att_test(daemon_integration_test
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/daemon/daemon_test.cpp ${ATT_SOURCE_ROOT}/tools/attentionctl/client.cpp
    DEPS nlohmann_json::nlohmann_json
    LABELS daemon integration TIMEOUT 600)  # ~50 s in the ci build, ~100 s under ASan on a quiet 2-core machine
  target_compile_definitions(daemon_integration_test PRIVATE ATTENTIOND_BIN="$<TARGET_FILE:attentiond>")
  target_include_directories(daemon_integration_test PRIVATE ${ATT_SOURCE_ROOT})
  add_dependencies(daemon_integration_test attentiond)

  att_test(daemon_configs_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/daemon/configs_test.cpp DEPS att_daemon
    LABELS daemon TIMEOUT 120)
  if(TARGET att_sim)
    target_compile_definitions(daemon_configs_test PRIVATE ATT_HAVE_SIM_WORLD=1)
  endif()

  att_test(daemon_sinks_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/daemon/sinks_test.cpp DEPS att_daemon
    LABELS daemon TIMEOUT 120)

  add_test(NAME config_doc_current
    COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:attentiond> -DDOC=${ATT_SOURCE_ROOT}/docs/config.md
            -DFAKE_CONFIG=${ATT_SOURCE_ROOT}/config/attentiond-fake.yaml -P ${CMAKE_CURRENT_LIST_DIR}/daemon/config_doc_check.cmake)
  set_tests_properties(config_doc_current PROPERTIES LABELS "daemon;docs" TIMEOUT 60)

  add_test(NAME wiring_doc_current
    COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:attentiond> -DDOC=${ATT_SOURCE_ROOT}/docs/architecture.md
            -P ${CMAKE_CURRENT_LIST_DIR}/daemon/wiring_doc_check.cmake)
  set_tests_properties(wiring_doc_current PROPERTIES LABELS "daemon;docs" TIMEOUT 60)

  find_program(SYSTEMD_ANALYZE systemd-analyze)
  if(SYSTEMD_ANALYZE)
    add_test(NAME systemd_verify
      COMMAND ${CMAKE_COMMAND} -DANALYZE=${SYSTEMD_ANALYZE} -DUNIT_DIR=${ATT_SOURCE_ROOT}/systemd
              -DBIN=$<TARGET_FILE:attentiond> -P ${CMAKE_CURRENT_LIST_DIR}/daemon/systemd_check.cmake)
    set_tests_properties(systemd_verify PROPERTIES LABELS "daemon;systemd" TIMEOUT 120)
  endif()
endif()

if(TARGET att_daemon)
  att_test(daemon_record_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/daemon/record_test.cpp DEPS att_daemon
    LABELS daemon record TIMEOUT 120)
endif()
