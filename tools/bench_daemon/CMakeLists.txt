# Benchmarks of the daemon: queue hand-off latency (Google Benchmark) and the idle load
# of the whole daemon on simulated hardware (a measuring tool, not a ctest).
att_benchmark(bench_daemon_handoff SOURCES handoff_bench.cpp DEPS att_daemon_core)
if(TARGET bench_daemon_handoff AND TARGET attentiond)
  target_compile_definitions(bench_daemon_handoff PRIVATE ATTENTIOND_BIN="$<TARGET_FILE:attentiond>")
endif()
if(TARGET attentiond)
  add_executable(bench_daemon_idle idle.cpp)
  target_link_libraries(bench_daemon_idle PRIVATE att_tools_common)
  target_compile_definitions(bench_daemon_idle PRIVATE ATTENTIOND_BIN="$<TARGET_FILE:attentiond>"
                             ATT_SOURCE_ROOT="${ATT_SOURCE_ROOT}")
  att_warnings(bench_daemon_idle)
endif()
# The stages in lockstep with the simulator: the event sequence of a scenario, for
# comparing two builds event for event; the test daemon_lockstep_demo checks the demo.
if(TARGET att_daemon AND TARGET att_sim)
  add_executable(daemon_lockstep_events lockstep_events.cpp)
  target_link_libraries(daemon_lockstep_events PRIVATE att_daemon att_sim)
  att_warnings(daemon_lockstep_events)
endif()
if(TARGET daemon_lockstep_events AND ATT_BUILD_TESTS)
  add_test(NAME daemon_lockstep_demo
    COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:daemon_lockstep_events> -DROOT=${ATT_SOURCE_ROOT}
            -P ${ATT_SOURCE_ROOT}/tests/daemon/lockstep_demo_check.cmake)
  set_tests_properties(daemon_lockstep_demo PROPERTIES LABELS "daemon;sim;heavy" TIMEOUT 240)
endif()
if(TARGET daemon_lockstep_events AND ATT_BUILD_TESTS)
  add_test(NAME daemon_lockstep_record_replay
    COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:daemon_lockstep_events> -DROOT=${ATT_SOURCE_ROOT}
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/record-replay -P ${ATT_SOURCE_ROOT}/tests/daemon/lockstep_replay_check.cmake)
  set_tests_properties(daemon_lockstep_record_replay PROPERTIES LABELS "daemon;sim;record;heavy" TIMEOUT 400)
endif()
