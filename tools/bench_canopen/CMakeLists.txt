# tools/bench_canopen: CANopen wire-format micro benchmarks and the 100 Hz SYNC/PDO
# cycle jitter of the master with three simulated drives (in-process bus).
att_benchmark(bench_canopen SOURCES bench_canopen.cpp DEPS att_canopen)
