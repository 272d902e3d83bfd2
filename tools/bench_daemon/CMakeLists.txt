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
