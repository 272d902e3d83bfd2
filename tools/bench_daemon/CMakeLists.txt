# Benchmarks of the daemon: queue hand-off latency (Google Benchmark) and the idle load
# of the whole daemon on simulated hardware (a measuring tool, not a ctest).
att_benchmark(bench_daemon_handoff SOURCES handoff_bench.cpp DEPS att_daemon_core)
if(TARGET bench_daemon_handoff AND TARGET attentiond)
  target_compile_definitions(bench_daemon_handoff PRIVATE ATTENTIOND_BIN="$<TARGET_FILE:attentiond>")
endif()
if(TARGET attentiond)
  add_executable(bench_daemon_idle idle.cpp)
  target_compile_definitions(bench_daemon_idle PRIVATE ATTENTIOND_BIN="$<TARGET_FILE:attentiond>"
                             ATT_SOURCE_ROOT="${ATT_SOURCE_ROOT}")
  att_warnings(bench_daemon_idle)
endif()
# The stages in lockstep with the simulator: the event sequence of a scenario, for
# comparing two builds event for event (not a ctest).
if(TARGET att_daemon AND TARGET att_sim)
  add_executable(daemon_lockstep_events lockstep_events.cpp)
  target_link_libraries(daemon_lockstep_events PRIVATE att_daemon att_sim)
  att_warnings(daemon_lockstep_events)
endif()
