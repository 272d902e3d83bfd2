att_benchmark(bench_hokuyo SOURCES bench_scip.cpp DEPS att_hokuyo)
