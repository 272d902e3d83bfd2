# Google Benchmark suite of the simulated world (issue 3): laser rendering, scene
# flattening, ground truth, and lockstep runs with the full sensor set (realtime factor).
# Run: build/<dir>/tools/bench_sim/bench_sim [--benchmark_filter=...]
att_benchmark(bench_sim SOURCES bench_sim.cpp DEPS att_sim)
