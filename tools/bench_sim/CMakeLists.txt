# Google Benchmark suite of the simulated world (issue 3): laser rendering, scene
# flattening, ground truth, and lockstep runs with the full sensor set (realtime factor).
# Run: build/<dir>/tools/bench_sim/bench_sim [--benchmark_filter=...]
att_benchmark(bench_sim SOURCES bench_sim.cpp DEPS att_sim)
# sim_hash: FNV hashes of bench-room frames and lockstep samples (bit-exactness check for
# renderer changes). Run: build/<dir>/tools/bench_sim/sim_hash config/scenarios/three_people.yaml
if(ATT_BUILD_BENCHMARKS)
  att_executable(sim_hash "sim_hash.cpp" "att_sim")
endif()
