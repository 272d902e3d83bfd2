# Benchmarks of the laser person detectors (issue 4). Not a ctest; run by hand:
#   build/<dir>/tools/bench_people/bench_people
att_benchmark(bench_people SOURCES bench_people.cpp DEPS att_core_people)
