# Google Benchmark suite of the simulator's image renderers (drivers/sim/render_*.cpp).
# Run: build/<dir>/tools/bench_render/bench_render [--benchmark_filter=...]
att_benchmark(bench_render SOURCES bench_render.cpp DEPS att_sim)
