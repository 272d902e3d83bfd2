# Google Benchmark suite of the showing-gesture pipeline (issue 6).
att_benchmark(bench_showing SOURCES bench_showing.cpp DEPS att_core_showing)
